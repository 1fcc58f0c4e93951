#pragma once
// VtkGlWidget: hosts a vtkGenericOpenGLRenderWindow inside a QOpenGLWidget (Debian's VTK ships
// its Qt module for Qt 5 only). VTK renders into its own framebuffer during paintGL; the widget
// then blits that image into the QOpenGLWidget's framebuffer. Mouse, wheel, key and resize
// events go to a vtkGenericRenderWindowInteractor. Renders are requested with update(): VTK's
// own render requests (interactor styles, widgets) are turned into update() calls too.
#include <QOpenGLWidget>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkObject;

namespace demea::studio {

class VtkGlWidget : public QOpenGLWidget {
  Q_OBJECT
 public:
  explicit VtkGlWidget(QWidget* parent = nullptr);
  ~VtkGlWidget() override;

  // The surface format VTK needs (OpenGL 3.2 core, depth and stencil, no multisampling); call
  // QSurfaceFormat::setDefaultFormat(VtkGlWidget::defaultFormat()) before QApplication exists.
  static QSurfaceFormat defaultFormat();

  vtkGenericOpenGLRenderWindow* renderWindow() const;
  void setRenderWindow(vtkGenericOpenGLRenderWindow* window);
  vtkGenericRenderWindowInteractor* interactor() const;

  // Quick frames keep software OpenGL (llvmpipe) up with slider drags and playback: the frames
  // requested through requestQuickFrame() render at quickScale() of the resolution per axis and
  // are stretched onto the widget, and one full-resolution frame follows once no quick frame was
  // asked for kSettleMs. quickScale 1 turns them off.
  void requestQuickFrame();
  void setQuickScale(double scale);
  double quickScale() const { return quick_scale_; }
  // Ends quick frames now, so the next paint is full resolution.
  void finishQuickFrames();
  // grabFramebuffer() at full resolution (ends quick frames first).
  QImage grabFullResolution();
  // Physical pixels of VTK's render window per widget pixel: devicePixelRatioF() times the scale
  // of the frame being shown. Map widget positions to VTK display coordinates with this.
  double renderPixelRatio() const { return devicePixelRatioF() * applied_scale_; }
  bool lastFrameWasQuick() const { return applied_scale_ < 1.0; }
  static constexpr int kSettleMs = 150;

  // Milliseconds the last paintGL took (VTK render plus blit).
  double lastPaintMilliseconds() const { return last_paint_ms_; }
  // Number of frames painted so far.
  long long framesPainted() const { return frames_painted_; }

 signals:
  void framePainted();

 protected:
  void initializeGL() override;
  void resizeGL(int w, int h) override;
  void paintGL() override;

  void mousePressEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void keyReleaseEvent(QKeyEvent* event) override;
  void enterEvent(QEnterEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  void onWindowEvent(vtkObject* caller, unsigned long event_id, void* call_data);
  void onInteractorRender(vtkObject* caller, unsigned long event_id, void* call_data);
  void connectObservers();
  void disconnectObservers();
  void syncSize();
  void setEventPosition(const QPointF& position);
  void setModifiers(Qt::KeyboardModifiers modifiers);
  void releaseGraphics();

  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  unsigned long window_observers_[5] = {0, 0, 0, 0, 0};
  unsigned long render_observer_ = 0;
  class QTimer* settle_timer_ = nullptr;
  double quick_scale_ = 0.5, applied_scale_ = 1.0;
  bool quick_ = false;
  bool gl_ready_ = false;
  bool in_paint_ = false;
  double last_paint_ms_ = 0;
  long long frames_painted_ = 0;
};

}  // namespace demea::studio
