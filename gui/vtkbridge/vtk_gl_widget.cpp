#include "vtk_gl_widget.hpp"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFramebufferObject>
#include <QPainter>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWheelEvent>
#include <QWindow>
#include <algorithm>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkOpenGLState.h>
#include <vtkRendererCollection.h>

namespace demea::studio {

namespace {

// vtkCallbackCommand trampoline into a member function.
template <void (VtkGlWidget::*Method)(vtkObject*, unsigned long, void*)>
unsigned long observe(vtkObject* subject, unsigned long event, VtkGlWidget* widget) {
  vtkNew<vtkCallbackCommand> command;
  command->SetClientData(widget);
  command->SetCallback([](vtkObject* caller, unsigned long id, void* client, void* data) {
    (static_cast<VtkGlWidget*>(client)->*Method)(caller, id, data);
  });
  return subject->AddObserver(event, command);
}

// Qt key to the X11-style keysym VTK's interactor styles compare against.
const char* keysym_for(int key) {
  switch (key) {
    case Qt::Key_Left: return "Left";
    case Qt::Key_Right: return "Right";
    case Qt::Key_Up: return "Up";
    case Qt::Key_Down: return "Down";
    case Qt::Key_Shift: return "Shift_L";
    case Qt::Key_Control: return "Control_L";
    case Qt::Key_Alt: return "Alt_L";
    case Qt::Key_Escape: return "Escape";
    case Qt::Key_Return: return "Return";
    case Qt::Key_Space: return "space";
    default: return nullptr;
  }
}

bool is_forwarded_input(QEvent::Type type) {
  switch (type) {
    case QEvent::MouseButtonPress:
    case QEvent::MouseButtonRelease:
    case QEvent::MouseButtonDblClick:
    case QEvent::MouseMove:
    case QEvent::Wheel:
    case QEvent::KeyPress:
    case QEvent::KeyRelease:
    case QEvent::Enter:
    case QEvent::Leave:
      return true;
    default:
      return false;
  }
}

}  // namespace

// The native window frames are swapped onto. It takes no keyboard focus (the widget keeps it, so
// shortcuts and the focus chain stay Qt's), and hands its input to the widget: the window's
// coordinates are the widget's, since the container fills the widget.
class VtkGlWidget::Surface : public QWindow {
 public:
  explicit Surface(VtkGlWidget* owner) : owner_(owner) {
    setSurfaceType(QSurface::OpenGLSurface);
    setFormat(QSurfaceFormat::defaultFormat());
    setFlag(Qt::WindowDoesNotAcceptFocus);
  }

 protected:
  bool event(QEvent* event) override {
    if (is_forwarded_input(event->type())) {
      if (event->type() == QEvent::MouseButtonPress && (owner_->focusPolicy() & Qt::ClickFocus))
        owner_->setFocus(Qt::MouseFocusReason);
      QCoreApplication::sendEvent(owner_, event);
      return true;
    }
    return QWindow::event(event);
  }
  void exposeEvent(QExposeEvent*) override {
    if (isExposed()) owner_->renderToScreen();
  }

 private:
  VtkGlWidget* owner_;
};

VtkGlWidget::VtkGlWidget(QWidget* parent) : QWidget(parent) {
  setFocusPolicy(Qt::StrongFocus);
  setMinimumSize(64, 64);
  surface_ = new Surface(this);
  QWidget* container = QWidget::createWindowContainer(surface_, this);
  container->setFocusPolicy(Qt::NoFocus);
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(container);
  settle_timer_ = new QTimer(this);
  settle_timer_->setSingleShot(true);
  settle_timer_->setInterval(kSettleMs);
  connect(settle_timer_, &QTimer::timeout, this, &VtkGlWidget::finishQuickFrames);
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  setRenderWindow(window);
}

VtkGlWidget::~VtkGlWidget() {
  if (makeContextCurrent()) {
    releaseGraphics();
    context_->doneCurrent();
  }
  disconnectObservers();
}

QSurfaceFormat VtkGlWidget::defaultFormat() {
  QSurfaceFormat format;
  format.setRenderableType(QSurfaceFormat::OpenGL);
  format.setVersion(3, 2);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setSwapBehavior(QSurfaceFormat::DoubleBuffer);
  format.setRedBufferSize(8);
  format.setGreenBufferSize(8);
  format.setBlueBufferSize(8);
  format.setAlphaBufferSize(8);
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(8);
  format.setSamples(0);
  return format;
}

vtkGenericOpenGLRenderWindow* VtkGlWidget::renderWindow() const { return window_; }
vtkGenericRenderWindowInteractor* VtkGlWidget::interactor() const { return interactor_; }
QWindow* VtkGlWidget::surfaceWindow() const { return surface_; }

void VtkGlWidget::setRenderWindow(vtkGenericOpenGLRenderWindow* window) {
  if (window == window_) return;
  if (window_) {
    if (makeContextCurrent()) releaseGraphics();
    disconnectObservers();
  }
  window_ = window;
  gl_ready_ = false;
  if (!window_) return;
  window_->SetMultiSamples(0);  // llvmpipe: multisampled VTK framebuffers cost more than they give
  window_->SetOwnContext(false);
  window_->SetFrameBlitModeToNoBlit();
  window_->SetReadyForRendering(false);
  interactor_ = vtkGenericRenderWindowInteractor::SafeDownCast(window_->GetInteractor());
  if (!interactor_) {
    interactor_ = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
    interactor_->SetRenderWindow(window_);
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    interactor_->SetInteractorStyle(style);
  }
  // Interaction asks for renders; they become render requests instead of immediate renders.
  interactor_->EnableRenderOff();
  interactor_->Initialize();
  connectObservers();
  syncSize();
  requestRender();
}

void VtkGlWidget::connectObservers() {
  const unsigned long events[5] = {vtkCommand::WindowMakeCurrentEvent, vtkCommand::WindowIsCurrentEvent,
                                   vtkCommand::WindowFrameEvent, vtkCommand::WindowSupportsOpenGLEvent,
                                   vtkCommand::WindowIsDirectEvent};
  for (int i = 0; i < 5; ++i)
    window_observers_[i] = observe<&VtkGlWidget::onWindowEvent>(window_, events[i], this);
  render_observer_ = observe<&VtkGlWidget::onInteractorRender>(interactor_, vtkCommand::RenderEvent, this);
}

void VtkGlWidget::disconnectObservers() {
  if (window_)
    for (unsigned long& id : window_observers_) {
      window_->RemoveObserver(id);
      id = 0;
    }
  if (interactor_) interactor_->RemoveObserver(render_observer_);
  render_observer_ = 0;
}

void VtkGlWidget::releaseGraphics() {
  if (window_ && gl_ready_) {
    window_->ReleaseGraphicsResources(window_);
    window_->SetReadyForRendering(false);
  }
  gl_ready_ = false;
}

bool VtkGlWidget::makeContextCurrent() {
  if (!context_) {
    auto context = std::make_unique<QOpenGLContext>();
    context->setFormat(surface_->requestedFormat());
    if (QOpenGLContext* shared = QOpenGLContext::globalShareContext()) context->setShareContext(shared);
    if (!context->create()) return false;
    context_ = std::move(context);
  }
  QSurface* target = surface_;
  if (!surface_->handle()) {  // not shown yet: VTK renders into its own framebuffer all the same
    if (!offscreen_) {
      offscreen_ = std::make_unique<QOffscreenSurface>();
      offscreen_->setFormat(context_->format());
      offscreen_->create();
    }
    target = offscreen_.get();
  }
  return context_->makeCurrent(target);
}

void VtkGlWidget::onWindowEvent(vtkObject*, unsigned long event_id, void* call_data) {
  switch (event_id) {
    case vtkCommand::WindowMakeCurrentEvent:
      if (QOpenGLContext::currentContext() != context_.get()) makeContextCurrent();
      break;
    case vtkCommand::WindowIsCurrentEvent:
      *static_cast<bool*>(call_data) = context_ && QOpenGLContext::currentContext() == context_.get();
      break;
    case vtkCommand::WindowFrameEvent:
      if (!in_render_) requestRender();
      break;
    case vtkCommand::WindowSupportsOpenGLEvent:
    case vtkCommand::WindowIsDirectEvent:
      *static_cast<int*>(call_data) = 1;
      break;
    default:
      break;
  }
}

void VtkGlWidget::onInteractorRender(vtkObject*, unsigned long, void*) { requestRender(); }

void VtkGlWidget::requestRender() {
  if (render_queued_) return;
  render_queued_ = true;
  // A posted call, not QWindow::requestUpdate(): that waits for Qt's update timer (5 ms unless
  // QT_QPA_UPDATE_IDLE_TIME says otherwise).
  QMetaObject::invokeMethod(this, &VtkGlWidget::renderToScreen, Qt::QueuedConnection);
}

void VtkGlWidget::requestQuickFrame() {
  if (quick_scale_ < 1.0) {
    quick_ = true;
    settle_timer_->start();
  }
  requestRender();
}

void VtkGlWidget::setQuickScale(double scale) {
  quick_scale_ = std::clamp(scale, 0.1, 1.0);
  if (quick_scale_ >= 1.0) finishQuickFrames();
}

void VtkGlWidget::finishQuickFrames() {
  settle_timer_->stop();
  if (!quick_ && applied_scale_ >= 1.0) return;
  quick_ = false;
  requestRender();
}

QSize VtkGlWidget::physicalSize() const {
  const double ratio = devicePixelRatioF();
  return {std::max(1, static_cast<int>(width() * ratio + 0.5)), std::max(1, static_cast<int>(height() * ratio + 0.5))};
}

void VtkGlWidget::syncSize() {
  if (!window_) return;
  applied_scale_ = quick_ ? quick_scale_ : 1.0;
  const double ratio = renderPixelRatio();
  const int w = std::max(1, static_cast<int>(width() * ratio + 0.5));
  const int h = std::max(1, static_cast<int>(height() * ratio + 0.5));
  // Text (captions, scalar bars) is sized in points: scale VTK's 72 dpi with the pixels, so that
  // labels keep their size on HiDPI screens and in quick frames.
  window_->SetDPI(std::max(1, static_cast<int>(72 * ratio + 0.5)));
  window_->SetSize(w, h);
  interactor_->UpdateSize(w, h);
  interactor_->InvokeEvent(vtkCommand::ConfigureEvent, nullptr);
}

void VtkGlWidget::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  if (gl_ready_) makeContextCurrent();
  syncSize();
  requestRender();
}

bool VtkGlWidget::prepareVtk() {
  if (!window_ || !makeContextCurrent()) return false;
  if (!gl_ready_) {
    window_->SetReadyForRendering(true);
    window_->InitializeFromCurrentContext();
    window_->SetIsCurrent(true);
    gl_ready_ = true;
  }
  syncSize();
  return true;
}

void VtkGlWidget::renderVtk() {
  in_render_ = true;
  vtkOpenGLState* state = window_->GetState();
  state->Reset();  // Qt changed GL state behind VTK's cache since the last frame
  state->Push();
  window_->Render();
  state->Pop();
  in_render_ = false;
  // Rendering may have switched contexts (e.g. a progress event repainting another view).
  if (QOpenGLContext::currentContext() != context_.get()) makeContextCurrent();
}

void VtkGlWidget::blitInto(unsigned framebuffer, int width, int height) {
  // VTK's display framebuffer holds the finished frame; a quick frame is smaller and stretched.
  const int* size = window_->GetSize();
  vtkOpenGLState* state = window_->GetState();
  state->PushFramebufferBindings();
  state->vtkglBindFramebuffer(GL_DRAW_FRAMEBUFFER, framebuffer);
  state->vtkglDisable(GL_SCISSOR_TEST);
  window_->BlitDisplayFramebuffer(0, 0, 0, size[0], size[1], 0, 0, width, height, GL_COLOR_BUFFER_BIT,
                                  lastFrameWasQuick() ? GL_LINEAR : GL_NEAREST);
  state->PopFramebufferBindings();
}

void VtkGlWidget::renderToScreen() {
  render_queued_ = false;
  if (!surface_->isExposed() || !prepareVtk()) return;  // an expose renders later
  QElapsedTimer timer;
  timer.start();
  renderVtk();
  const QSize full = physicalSize();
  blitInto(context_->defaultFramebufferObject(), full.width(), full.height());
  last_paint_ms_ = static_cast<double>(timer.nsecsElapsed()) * 1e-6;
  timer.restart();
  context_->swapBuffers(surface_);
  last_swap_ms_ = static_cast<double>(timer.nsecsElapsed()) * 1e-6;
  ++frames_painted_;
  emit framePainted();
}

QImage VtkGlWidget::grabFullResolution() {
  finishQuickFrames();
  if (!prepareVtk()) return {};
  const QSize full = physicalSize();
  QOpenGLFramebufferObject target(full);  // made before VTK's render: it rebinds Qt's framebuffer
  renderVtk();
  blitInto(target.handle(), full.width(), full.height());
  QImage image = target.toImage().convertToFormat(QImage::Format_ARGB32_Premultiplied);
  image.setDevicePixelRatio(devicePixelRatioF());
  return image;
}

QImage grab_with_views(QWidget* target) {
  QImage image = target->grab().toImage();
  QPainter painter(&image);
  QList<VtkGlWidget*> views = target->findChildren<VtkGlWidget*>();
  if (auto* self = qobject_cast<VtkGlWidget*>(target)) views.prepend(self);
  for (VtkGlWidget* view : views) {
    if (!view->isVisible()) continue;
    const QImage frame = view->grabFullResolution();
    if (frame.isNull()) continue;
    const QPoint offset = view->mapTo(target, QPoint(0, 0));
    painter.save();
    painter.setClipRegion(view->visibleRegion().translated(offset));
    painter.drawImage(QRectF(offset, QSizeF(view->size())), frame);
    painter.restore();
  }
  return image;
}

void VtkGlWidget::setEventPosition(const QPointF& position) {
  const double ratio = renderPixelRatio();
  interactor_->SetEventInformationFlipY(static_cast<int>(position.x() * ratio + 0.5),
                                        static_cast<int>(position.y() * ratio + 0.5));
}

void VtkGlWidget::setModifiers(Qt::KeyboardModifiers modifiers) {
  interactor_->SetControlKey(modifiers.testFlag(Qt::ControlModifier) ? 1 : 0);
  interactor_->SetShiftKey(modifiers.testFlag(Qt::ShiftModifier) ? 1 : 0);
  interactor_->SetAltKey(modifiers.testFlag(Qt::AltModifier) ? 1 : 0);
}

void VtkGlWidget::mousePressEvent(QMouseEvent* event) {
  if (!interactor_) return;
  setModifiers(event->modifiers());
  setEventPosition(event->position());
  interactor_->SetRepeatCount(0);
  switch (event->button()) {
    case Qt::LeftButton: interactor_->InvokeEvent(vtkCommand::LeftButtonPressEvent, event); break;
    case Qt::MiddleButton: interactor_->InvokeEvent(vtkCommand::MiddleButtonPressEvent, event); break;
    case Qt::RightButton: interactor_->InvokeEvent(vtkCommand::RightButtonPressEvent, event); break;
    default: break;
  }
}

void VtkGlWidget::mouseDoubleClickEvent(QMouseEvent* event) {
  if (!interactor_) return;
  setModifiers(event->modifiers());
  setEventPosition(event->position());
  interactor_->SetRepeatCount(1);
  if (event->button() == Qt::LeftButton) interactor_->InvokeEvent(vtkCommand::LeftButtonDoubleClickEvent, event);
}

void VtkGlWidget::mouseReleaseEvent(QMouseEvent* event) {
  if (!interactor_) return;
  setModifiers(event->modifiers());
  setEventPosition(event->position());
  switch (event->button()) {
    case Qt::LeftButton: interactor_->InvokeEvent(vtkCommand::LeftButtonReleaseEvent, event); break;
    case Qt::MiddleButton: interactor_->InvokeEvent(vtkCommand::MiddleButtonReleaseEvent, event); break;
    case Qt::RightButton: interactor_->InvokeEvent(vtkCommand::RightButtonReleaseEvent, event); break;
    default: break;
  }
}

void VtkGlWidget::mouseMoveEvent(QMouseEvent* event) {
  if (!interactor_) return;
  setModifiers(event->modifiers());
  setEventPosition(event->position());
  interactor_->InvokeEvent(vtkCommand::MouseMoveEvent, event);
}

void VtkGlWidget::wheelEvent(QWheelEvent* event) {
  if (!interactor_) return;
  setModifiers(event->modifiers());
  setEventPosition(event->position());
  const int delta = event->angleDelta().y();
  if (delta > 0) interactor_->InvokeEvent(vtkCommand::MouseWheelForwardEvent, event);
  if (delta < 0) interactor_->InvokeEvent(vtkCommand::MouseWheelBackwardEvent, event);
  event->accept();
}

void VtkGlWidget::keyPressEvent(QKeyEvent* event) {
  if (!interactor_) return;
  setModifiers(event->modifiers());
  const QByteArray text = event->text().toLatin1();
  const char code = text.isEmpty() ? 0 : text[0];
  const char* sym = keysym_for(event->key());
  interactor_->SetKeyCode(code);
  interactor_->SetKeySym(sym ? sym : (text.isEmpty() ? "None" : text.constData()));
  interactor_->SetRepeatCount(event->isAutoRepeat() ? 1 : 0);
  interactor_->InvokeEvent(vtkCommand::KeyPressEvent, event);
  if (code) interactor_->InvokeEvent(vtkCommand::CharEvent, event);
}

void VtkGlWidget::keyReleaseEvent(QKeyEvent* event) {
  if (!interactor_) return;
  setModifiers(event->modifiers());
  const QByteArray text = event->text().toLatin1();
  interactor_->SetKeyCode(text.isEmpty() ? 0 : text[0]);
  interactor_->InvokeEvent(vtkCommand::KeyReleaseEvent, event);
}

void VtkGlWidget::enterEvent(QEnterEvent* event) {
  if (interactor_) interactor_->InvokeEvent(vtkCommand::EnterEvent, event);
}

void VtkGlWidget::leaveEvent(QEvent* event) {
  if (interactor_) interactor_->InvokeEvent(vtkCommand::LeaveEvent, event);
}

}  // namespace demea::studio
