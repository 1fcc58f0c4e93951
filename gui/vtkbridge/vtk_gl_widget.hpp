#pragma once
// VtkGlWidget: hosts a vtkGenericOpenGLRenderWindow in a native OpenGL window (a QWindow inside
// QWidget::createWindowContainer; Debian's VTK ships its Qt module for Qt 5 only). VTK renders into
// its own framebuffer; the widget blits that image into the native window and swaps it, so a frame
// reaches the screen without Qt composing the widget window (a QOpenGLWidget's frame is drawn into
// the top-level window by Qt each time: three quarters of a slider move on llvmpipe). Mouse, wheel,
// key and resize events go to a vtkGenericRenderWindowInteractor, and the native window's input
// events reach this widget's handlers, so subclasses see one stream. Renders are requested with
// requestRender(); VTK's own render requests (interactor styles, widgets) become requests too.
#include <QImage>
#include <QSurfaceFormat>
#include <QWidget>
#include <memory>
#include <vtkNew.h>
#include <vtkSmartPointer.h>

class QOpenGLContext;
class QOffscreenSurface;
class QWindow;
class vtkGenericOpenGLRenderWindow;
class vtkGenericRenderWindowInteractor;
class vtkObject;

namespace demea::studio {

class VtkGlWidget : public QWidget {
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
  // The native window the frames are shown in (what the window system delivers input to).
  QWindow* surfaceWindow() const;

  // Asks for a new frame; requests coalesce into one render from the event loop. A window that is
  // not exposed renders once it is.
  void requestRender();

  // Quick frames keep software OpenGL (llvmpipe) up with slider drags and playback: the frames
  // requested through requestQuickFrame() render at quickScale() of the resolution per axis and
  // are stretched onto the widget, and one full-resolution frame follows once no quick frame was
  // asked for kSettleMs. quickScale 1 turns them off.
  void requestQuickFrame();
  void setQuickScale(double scale);
  double quickScale() const { return quick_scale_; }
  // Ends quick frames now, so the next frame is full resolution.
  void finishQuickFrames();
  // The view's image at full resolution, rendered now into an offscreen framebuffer through the
  // same blit as the screen's frames (ends quick frames first); null when OpenGL is unavailable.
  QImage grabFullResolution();
  // Physical pixels of VTK's render window per widget pixel: devicePixelRatioF() times the scale
  // of the frame being shown. Map widget positions to VTK display coordinates with this.
  double renderPixelRatio() const { return devicePixelRatioF() * applied_scale_; }
  bool lastFrameWasQuick() const { return applied_scale_ < 1.0; }
  static constexpr int kSettleMs = 150;

  // Milliseconds the last frame's VTK render plus blit took, and its buffer swap after that.
  double lastPaintMilliseconds() const { return last_paint_ms_; }
  double lastSwapMilliseconds() const { return last_swap_ms_; }
  // Number of frames shown so far.
  long long framesPainted() const { return frames_painted_; }

 signals:
  // A frame was swapped onto the screen.
  void framePainted();

 protected:
  void resizeEvent(QResizeEvent* event) override;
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
  class Surface;
  void onWindowEvent(vtkObject* caller, unsigned long event_id, void* call_data);
  void onInteractorRender(vtkObject* caller, unsigned long event_id, void* call_data);
  void connectObservers();
  void disconnectObservers();
  bool makeContextCurrent();
  bool prepareVtk();
  void renderVtk();
  void blitInto(unsigned framebuffer, int width, int height);
  void renderToScreen();
  void syncSize();
  QSize physicalSize() const;
  void setEventPosition(const QPointF& position);
  void setModifiers(Qt::KeyboardModifiers modifiers);
  void releaseGraphics();

  Surface* surface_ = nullptr;  // owned by its container widget
  std::unique_ptr<QOpenGLContext> context_;
  std::unique_ptr<QOffscreenSurface> offscreen_;  // current surface while the window has none
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> interactor_;
  unsigned long window_observers_[5] = {0, 0, 0, 0, 0};
  unsigned long render_observer_ = 0;
  class QTimer* settle_timer_ = nullptr;
  double quick_scale_ = 0.5, applied_scale_ = 1.0;
  bool quick_ = false;
  bool gl_ready_ = false;
  bool in_render_ = false;
  bool render_queued_ = false;
  double last_paint_ms_ = 0, last_swap_ms_ = 0;
  long long frames_painted_ = 0;
};

// `target` as a picture, the way a user sees it: QWidget::grab() with each visible VtkGlWidget's
// frame painted over its place (native windows are not part of a widget grab).
QImage grab_with_views(QWidget* target);

}  // namespace demea::studio
