#include "vtk_gl_widget.hpp"

#include <QElapsedTimer>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLExtraFunctions>
#include <QSurfaceFormat>
#include <QTimer>
#include <QWheelEvent>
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

}  // namespace

VtkGlWidget::VtkGlWidget(QWidget* parent) : QOpenGLWidget(parent) {
  setFocusPolicy(Qt::StrongFocus);
  setUpdateBehavior(QOpenGLWidget::NoPartialUpdate);
  setMouseTracking(true);
  setMinimumSize(64, 64);
  settle_timer_ = new QTimer(this);
  settle_timer_->setSingleShot(true);
  settle_timer_->setInterval(kSettleMs);
  connect(settle_timer_, &QTimer::timeout, this, &VtkGlWidget::finishQuickFrames);
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  setRenderWindow(window);
}

VtkGlWidget::~VtkGlWidget() {
  makeCurrent();
  releaseGraphics();
  doneCurrent();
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

void VtkGlWidget::setRenderWindow(vtkGenericOpenGLRenderWindow* window) {
  if (window == window_) return;
  if (window_) {
    makeCurrent();
    releaseGraphics();
    doneCurrent();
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
  // Interaction asks for renders; they become paint requests instead of out-of-paint renders.
  interactor_->EnableRenderOff();
  interactor_->Initialize();
  connectObservers();
  if (context()) {  // already initialised: adopt the window now
    makeCurrent();
    initializeGL();
    doneCurrent();
  }
  update();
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

void VtkGlWidget::onWindowEvent(vtkObject*, unsigned long event_id, void* call_data) {
  switch (event_id) {
    case vtkCommand::WindowMakeCurrentEvent:
      // Only switch the context: QOpenGLWidget::makeCurrent() would also bind the widget's
      // framebuffer, and VTK must keep rendering into its own.
      if (context() && QOpenGLContext::currentContext() != context())
        context()->makeCurrent(context()->surface());
      break;
    case vtkCommand::WindowIsCurrentEvent:
      *static_cast<bool*>(call_data) = context() && QOpenGLContext::currentContext() == context();
      break;
    case vtkCommand::WindowFrameEvent:
      if (!in_paint_) update();
      break;
    case vtkCommand::WindowSupportsOpenGLEvent:
    case vtkCommand::WindowIsDirectEvent:
      *static_cast<int*>(call_data) = 1;
      break;
    default:
      break;
  }
}

void VtkGlWidget::onInteractorRender(vtkObject*, unsigned long, void*) { update(); }

void VtkGlWidget::initializeGL() {
  if (!window_) return;
  window_->SetReadyForRendering(true);
  window_->InitializeFromCurrentContext();
  window_->SetIsCurrent(true);
  gl_ready_ = true;
  syncSize();
}

void VtkGlWidget::requestQuickFrame() {
  if (quick_scale_ < 1.0) {
    quick_ = true;
    settle_timer_->start();
  }
  update();  // repaint() (no pacing by the window's update timer) measured slower: 36 vs 32 ms
}

void VtkGlWidget::setQuickScale(double scale) {
  quick_scale_ = std::clamp(scale, 0.1, 1.0);
  if (quick_scale_ >= 1.0) finishQuickFrames();
}

void VtkGlWidget::finishQuickFrames() {
  settle_timer_->stop();
  if (!quick_ && applied_scale_ >= 1.0) return;
  quick_ = false;
  update();
}

QImage VtkGlWidget::grabFullResolution() {
  finishQuickFrames();
  return grabFramebuffer();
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

void VtkGlWidget::resizeGL(int, int) { syncSize(); }

void VtkGlWidget::paintGL() {
  QOpenGLExtraFunctions* gl = context()->extraFunctions();
  if (!window_ || !gl_ready_) {
    gl->glClearColor(0.2f, 0.2f, 0.2f, 1.0f);
    gl->glClear(GL_COLOR_BUFFER_BIT);
    return;
  }
  QElapsedTimer timer;
  timer.start();
  syncSize();
  in_paint_ = true;
  vtkOpenGLState* state = window_->GetState();
  state->Reset();  // Qt changed GL state behind VTK's cache since the last frame
  state->Push();
  window_->Render();
  state->Pop();
  in_paint_ = false;

  // Rendering may have switched contexts (e.g. a progress event repainting another widget).
  if (QOpenGLContext::currentContext() != context()) makeCurrent();
  // VTK's display framebuffer holds the finished frame; copy it into the widget's framebuffer.
  // A quick frame is smaller and gets stretched onto the whole widget.
  const int* size = window_->GetSize();
  const double ratio = devicePixelRatioF();
  const int full_w = static_cast<int>(width() * ratio + 0.5), full_h = static_cast<int>(height() * ratio + 0.5);
  state->PushFramebufferBindings();
  state->vtkglBindFramebuffer(GL_DRAW_FRAMEBUFFER, defaultFramebufferObject());
  state->vtkglDisable(GL_SCISSOR_TEST);
  window_->BlitDisplayFramebuffer(0, 0, 0, size[0], size[1], 0, 0, full_w, full_h, GL_COLOR_BUFFER_BIT,
                                  lastFrameWasQuick() ? GL_LINEAR : GL_NEAREST);
  state->PopFramebufferBindings();
  gl->glBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
  last_paint_ms_ = static_cast<double>(timer.nsecsElapsed()) * 1e-6;
  ++frames_painted_;
  emit framePainted();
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
