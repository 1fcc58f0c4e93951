#include "monkey/monkey_actions.hpp"

#if DEMEA_STUDIO_WITH_MODEL
#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDialog>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QMouseEvent>
#include <QProgressDialog>
#include <QSlider>
#include <QSpinBox>
#include <QToolBar>
#include <QUndoStack>
#include <QWheelEvent>
#include <filesystem>

#include "editing/edit_controller.hpp"
#include "event_wait.hpp"
#include "export_choices.hpp"
#include "main_window.hpp"
#include "panels/latent_map_panel.hpp"
#include "panels/latent_panel.hpp"
#include "views/latent_map_view.hpp"
#include "views/mesh_view.hpp"
#include "workers/polled_job.hpp"

namespace demea::studio {

namespace {

namespace fs = std::filesystem;

template <class T>
const T& pick(std::mt19937& rng, const std::vector<T>& from) {
  return from[std::uniform_int_distribution<size_t>(0, from.size() - 1)(rng)];
}

int uniform(std::mt19937& rng, int low, int high) { return std::uniform_int_distribution<int>(low, std::max(low, high))(rng); }
bool chance(std::mt19937& rng, double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; }

std::string text_of(const QString& text) { return QString(text).remove('&').simplified().toStdString(); }

// The windows a user sees and may click in: Studio's own, not the dialogs the answerer handles.
std::vector<QWidget*> user_windows() {
  std::vector<QWidget*> windows;
  for (QWidget* top : QApplication::topLevelWidgets())
    if (top->isVisible() && !qobject_cast<QMessageBox*>(top) && !qobject_cast<QFileDialog*>(top) &&
        !qobject_cast<QProgressDialog*>(top) && !qobject_cast<QMenu*>(top))
      windows.push_back(top);
  return windows;
}

template <class T>
std::vector<T*> usable(const std::function<bool(T*)>& keep = {}) {
  std::vector<T*> found;
  for (QWidget* top : user_windows())
    for (T* widget : top->findChildren<T*>())
      if (widget->isVisible() && widget->isEnabled() && (!keep || keep(widget))) found.push_back(widget);
  return found;
}

void collect_actions(const QList<QAction*>& actions, std::vector<QAction*>& out) {
  for (QAction* action : actions) {
    if (action->menu()) collect_actions(action->menu()->actions(), out);
    else if (!action->isSeparator() && action->isEnabled() && action->isVisible()) out.push_back(action);
  }
}

void send_mouse(QWidget* widget, QEvent::Type type, const QPoint& at, Qt::MouseButton button, Qt::MouseButtons buttons,
                Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
  QMouseEvent event(type, QPointF(at), widget->mapToGlobal(QPointF(at)), button, buttons, modifiers);
  QApplication::sendEvent(widget, &event);
}

// A left-button drag in `steps` moves, the events processed between them as a hand's would be.
void drag(QWidget* widget, QPoint from, QPoint to, Qt::KeyboardModifiers modifiers, int steps) {
  send_mouse(widget, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton, modifiers);
  for (int k = 1; k <= steps; ++k) {
    send_mouse(widget, QEvent::MouseMove, from + (to - from) * k / steps, Qt::NoButton, Qt::LeftButton, modifiers);
    QApplication::processEvents();
  }
  send_mouse(widget, QEvent::MouseButtonRelease, to, Qt::LeftButton, Qt::NoButton, modifiers);
}

QPoint random_point(std::mt19937& rng, const QWidget* widget) {
  return {uniform(rng, 2, widget->width() - 3), uniform(rng, 2, widget->height() - 3)};
}

std::string folder_to_write(MonkeyContext& c) {
  const double p = std::uniform_real_distribution<double>(0, 1)(c.rng);
  return p < 0.6 ? c.sandbox.good : p < 0.8 ? c.sandbox.full : c.sandbox.readonly;
}

QAction* find_action(MainWindow& window, const QString& text) {
  for (QAction* action : window.findChildren<QAction*>())
    if (QString(action->text()).remove('&').startsWith(text)) return action;
  return nullptr;
}

ExportChoices random_choices(std::mt19937& rng) {
  ExportChoices choices;
  const int up = uniform(rng, 0, 2), units = uniform(rng, 0, 3);
  if (up == 1) choices.up = UpAxis::Y;
  if (up == 2) choices.up = UpAxis::Z;
  if (units > 0) choices.units = std::vector<std::string>{"m", "cm", "mm"}[static_cast<size_t>(units - 1)];
  choices.frames_per_second = pick(rng, std::vector<double>{1, 24, 30, 60});
  return choices;
}

QDockWidget* dock_of(QWidget* widget) {
  for (QWidget* w = widget; w; w = w->parentWidget())
    if (auto* dock = qobject_cast<QDockWidget*>(w)) return dock;
  return nullptr;
}

// --- the actions ---

void menu_action(MonkeyContext& c) {
  std::vector<QAction*> actions;
  collect_actions(c.window.menuBar()->actions(), actions);
  if (actions.empty()) return void(c.detail = "no menu action enabled");
  QAction* action = pick(c.rng, actions);
  c.detail = text_of(action->text());
  action->trigger();
}

void toolbar_button(MonkeyContext& c) {
  std::vector<QAction*> actions;
  for (QToolBar* bar : c.window.findChildren<QToolBar*>())
    for (QAction* action : bar->actions())
      if (!action->isSeparator() && action->isEnabled() && action->isVisible()) actions.push_back(action);
  if (actions.empty()) return void(c.detail = "no toolbar button enabled");
  QAction* action = pick(c.rng, actions);
  c.detail = text_of(action->text());
  action->trigger();
}

void panel_button(MonkeyContext& c) {
  const auto buttons = usable<QAbstractButton>();
  if (buttons.empty()) return void(c.detail = "no button");
  QAbstractButton* button = pick(c.rng, buttons);
  QDockWidget* dock = dock_of(button);
  c.detail = "\"" + text_of(button->text().isEmpty() ? button->toolTip().isEmpty() ? button->objectName() : button->toolTip()
                                                     : button->text()) +
             "\" in " + (dock ? text_of(dock->windowTitle()) : text_of(button->window()->windowTitle()));
  button->click();
}

void panel_value(MonkeyContext& c) {
  std::vector<QWidget*> widgets;
  for (QWidget* w : usable<QComboBox>()) widgets.push_back(w);
  for (QWidget* w : usable<QSpinBox>()) widgets.push_back(w);
  for (QWidget* w : usable<QDoubleSpinBox>()) widgets.push_back(w);
  for (QWidget* w : usable<QSlider>()) widgets.push_back(w);
  if (widgets.empty()) return void(c.detail = "no value to set");
  QWidget* widget = pick(c.rng, widgets);
  QDockWidget* dock = dock_of(widget);
  const std::string where = " in " + (dock ? text_of(dock->windowTitle()) : text_of(widget->window()->windowTitle()));
  if (auto* combo = qobject_cast<QComboBox*>(widget)) {
    if (combo->count() == 0) return void(c.detail = "empty combo box" + where);
    combo->setCurrentIndex(uniform(c.rng, 0, combo->count() - 1));
    c.detail = "combo box " + combo->objectName().toStdString() + " = \"" + text_of(combo->currentText()) + "\"" + where;
  } else if (auto* spin = qobject_cast<QSpinBox*>(widget)) {
    spin->setValue(uniform(c.rng, spin->minimum(), std::min(spin->maximum(), spin->minimum() + 1000)));
    c.detail = "spin box " + spin->objectName().toStdString() + " = " + std::to_string(spin->value()) + where;
  } else if (auto* field = qobject_cast<QDoubleSpinBox*>(widget)) {
    field->setValue(std::uniform_real_distribution<double>(field->minimum(), field->maximum())(c.rng));
    c.detail = "field " + field->objectName().toStdString() + " = " + std::to_string(field->value()) + where;
  } else if (auto* slider = qobject_cast<QSlider*>(widget)) {
    slider->setSliderDown(true);
    slider->setValue(uniform(c.rng, slider->minimum(), slider->maximum()));
    slider->setSliderDown(false);
    c.detail = "slider " + slider->objectName().toStdString() + " = " + std::to_string(slider->value()) + where;
  }
}

void latent_slider(MonkeyContext& c) {
  LatentPanel* latent = c.window.latentPanel();
  if (latent->size() == 0 || !latent->isEnabled()) return void(c.detail = "no latent sliders");
  const int dim = uniform(c.rng, 0, latent->size() - 1), steps = uniform(c.rng, 1, 8);
  QSlider* slider = latent->slider(dim);
  slider->setSliderDown(true);
  for (int k = 0; k < steps; ++k) {
    slider->setValue(uniform(c.rng, slider->minimum(), slider->maximum()));
    QApplication::processEvents();
  }
  slider->setSliderDown(false);
  c.detail = "dimension " + std::to_string(dim) + ", " + std::to_string(steps) + " moves to " + std::to_string(slider->value());
}

void view_gesture(MonkeyContext& c) {
  MeshView* view = c.window.view();
  const int kind = uniform(c.rng, 0, 5);
  if (kind <= 2) {
    if (!view->handleMode())
      if (QAction* handles = find_action(c.window, "Drag ED")) handles->setChecked(true);
    QApplication::processEvents();
    std::vector<int> on_screen;
    for (int l = 0; l < view->graphNodes().rows(); ++l)
      if (view->rect().adjusted(10, 10, -10, -10).contains(view->nodeScreenPosition(l))) on_screen.push_back(l);
    if (on_screen.empty()) {
      drag(view, random_point(c.rng, view), random_point(c.rng, view), Qt::NoModifier, 4);
      return void(c.detail = "drag in handle mode with no node on screen");
    }
    const int node = pick(c.rng, on_screen);
    const QPoint from = view->nodeScreenPosition(node);
    if (kind == 0) {
      const QPoint to = from + QPoint(uniform(c.rng, -60, 60), uniform(c.rng, -60, 60));
      drag(view, from, to, Qt::NoModifier, uniform(c.rng, 1, 8));
      c.detail = "drag node " + std::to_string(node) + " with " + std::to_string(c.window.editController()->state().selection().size()) +
                 " selected by (" + std::to_string(to.x() - from.x()) + ", " +
                 std::to_string(to.y() - from.y()) + ") px";
    } else if (kind == 1) {
      send_mouse(view, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton, Qt::ShiftModifier);
      send_mouse(view, QEvent::MouseButtonRelease, from, Qt::LeftButton, Qt::NoButton, Qt::ShiftModifier);
      c.detail = "shift-click node " + std::to_string(node);
    } else {
      const QPoint a = random_point(c.rng, view), b = random_point(c.rng, view);
      drag(view, a, b, Qt::ControlModifier, 3);
      c.detail = "box select: " + std::to_string(c.window.editController()->state().selection().size()) + " nodes selected";
    }
  } else if (kind == 3) {
    drag(view, random_point(c.rng, view), random_point(c.rng, view), Qt::NoModifier, uniform(c.rng, 1, 6));
    c.detail = std::string("camera drag") + (view->handleMode() ? " in handle mode" : "");
  } else if (kind == 4) {
    const QPoint at = random_point(c.rng, view);
    QWheelEvent wheel(QPointF(at), view->mapToGlobal(QPointF(at)), QPoint(), QPoint(0, uniform(c.rng, -2, 2) * 120), Qt::NoButton,
                      Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(view, &wheel);
    c.detail = "wheel";
  } else {
    const QPoint at = random_point(c.rng, view);
    send_mouse(view, QEvent::MouseButtonPress, at, Qt::LeftButton, Qt::LeftButton);
    send_mouse(view, QEvent::MouseButtonRelease, at, Qt::LeftButton, Qt::NoButton);
    c.detail = "click";
  }
}

void pin_or_unpin(MonkeyContext& c) {
  EditController* edit = c.window.editController();
  const Vertices& nodes = c.window.view()->graphNodes();
  if (!edit->active() || nodes.rows() == 0) return void(c.detail = "no graph to pin");
  std::vector<int> chosen;
  for (int k = uniform(c.rng, 1, 4); k > 0; --k) chosen.push_back(uniform(c.rng, 0, static_cast<int>(nodes.rows()) - 1));
  edit->state().select(chosen, chance(c.rng, 0.5) ? SelectionMode::Add : SelectionMode::Replace);
  const bool pin = chance(c.rng, 0.6);
  if (pin) edit->pinSelected();
  else edit->unpinSelected();
  c.detail = std::string(pin ? "pin " : "unpin ") + std::to_string(edit->state().selection().size()) + " selected nodes";
}

void latent_map(MonkeyContext& c) {
  LatentMapPanel* panel = c.window.latentMapPanel();
  if (!panel) return void(c.detail = "no latent map");
  if (QDockWidget* dock = dock_of(panel)) {
    dock->show();
    dock->raise();
  }
  QApplication::processEvents();
  LatentMapView* view = panel->view();
  if (!view->isVisible() || view->width() < 10 || view->height() < 10) return void(c.detail = "latent map not on screen");
  const int kind = uniform(c.rng, 0, 4);
  const QPoint a = random_point(c.rng, view), b = random_point(c.rng, view);
  if (kind == 0) {
    drag(view, a, b, Qt::NoModifier, uniform(c.rng, 1, 8));
    c.detail = "drag over the map";
  } else if (kind == 1) {
    drag(view, a, b, Qt::ShiftModifier, uniform(c.rng, 2, 8));
    c.detail = "shift-drag a path";
  } else if (kind == 2) {
    send_mouse(view, QEvent::MouseButtonPress, a, Qt::LeftButton, Qt::LeftButton);
    send_mouse(view, QEvent::MouseButtonRelease, a, Qt::LeftButton, Qt::NoButton);
    c.detail = "click the map";
  } else if (kind == 3) {
    for (int k = 0; k < 5; ++k) send_mouse(view, QEvent::MouseMove, random_point(c.rng, view), Qt::NoButton, Qt::NoButton);
    c.detail = "hover";
  } else {
    QWheelEvent wheel(QPointF(a), view->mapToGlobal(QPointF(a)), QPoint(), QPoint(0, uniform(c.rng, -3, 3) * 120), Qt::NoButton,
                      Qt::NoModifier, Qt::NoScrollPhase, false);
    QApplication::sendEvent(view, &wheel);
    c.detail = "zoom the map";
  }
}

void dock_move(MonkeyContext& c) {
  const auto docks = c.window.findChildren<QDockWidget*>();
  if (docks.isEmpty()) return;
  QDockWidget* dock = docks[uniform(c.rng, 0, static_cast<int>(docks.size()) - 1)];
  const std::string name = text_of(dock->windowTitle());
  switch (uniform(c.rng, 0, 4)) {
    case 0:
      dock->show();
      dock->raise();
      c.detail = "raise " + name;
      break;
    case 1:
      dock->setVisible(!dock->isVisible());
      c.detail = (dock->isVisible() ? "show " : "hide ") + name;
      break;
    case 2:
      dock->setFloating(!dock->isFloating());
      c.detail = (dock->isFloating() ? "float " : "dock ") + name;
      break;
    case 3: {
      const Qt::DockWidgetArea area = pick(c.rng, std::vector<Qt::DockWidgetArea>{Qt::LeftDockWidgetArea, Qt::RightDockWidgetArea,
                                                                                  Qt::TopDockWidgetArea, Qt::BottomDockWidgetArea});
      c.window.addDockWidget(area, dock);
      dock->show();
      c.detail = "move " + name + " to area " + std::to_string(static_cast<int>(area));
      break;
    }
    default: {
      QDockWidget* other = docks[uniform(c.rng, 0, static_cast<int>(docks.size()) - 1)];
      if (other != dock && !other->isFloating() && !dock->isFloating()) c.window.tabifyDockWidget(other, dock);
      c.detail = "tabify " + name + " with " + text_of(other->windowTitle());
    }
  }
}

void resize_window(MonkeyContext& c) {
  if (chance(c.rng, 0.15)) {
    if (c.window.isMaximized()) c.window.showNormal();
    else c.window.showMaximized();
    return void(c.detail = c.window.isMaximized() ? "maximize" : "restore size");
  }
  const int w = uniform(c.rng, 500, 1600), h = uniform(c.rng, 350, 1000);
  c.window.resize(w, h);
  c.detail = std::to_string(w) + " x " + std::to_string(h);
}

void undo_steps(MonkeyContext& c, bool redo) {
  QUndoStack* stack = c.window.editController()->undoStack();
  const int steps = chance(c.rng, 0.8) ? 1 : uniform(c.rng, 2, 12);
  int done = 0;
  for (int k = 0; k < steps; ++k) {
    if (redo ? !stack->canRedo() : !stack->canUndo()) break;
    redo ? stack->redo() : stack->undo();
    ++done;
    if (chance(c.rng, 0.5)) QApplication::processEvents();
  }
  c.detail = std::to_string(done) + " of " + std::to_string(steps) + " steps (index " + std::to_string(stack->index()) + " of " +
             std::to_string(stack->count()) + ")";
}

void save_session(MonkeyContext& c) {
  const std::string path = folder_to_write(c) + "/session-" + std::to_string(uniform(c.rng, 0, 3)) + ".demea-session";
  c.detail = path;
  c.window.saveSession(QString::fromStdString(path));
}

void open_session(MonkeyContext& c) {
  std::vector<std::string> sessions = c.files.sessions;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(c.sandbox.good, error))
    if (entry.path().extension() == ".demea-session") sessions.push_back(entry.path().string());
  for (const std::string& path : c.files.hostile) sessions.push_back(path);
  c.detail = pick(c.rng, sessions);
  c.window.openSession(QString::fromStdString(c.detail));
}

void open_file(MonkeyContext& c) {
  const double p = std::uniform_real_distribution<double>(0, 1)(c.rng);
  const std::vector<std::string>& from = p < 0.45 && !c.files.bundles.empty() ? c.files.bundles
                                         : p < 0.55 && !c.files.meshes.empty() ? c.files.meshes
                                                                              : c.files.hostile;
  c.detail = pick(c.rng, from);
  c.window.openFile(QString::fromStdString(c.detail));
}

void open_image(MonkeyContext& c) {
  if (chance(c.rng, 0.3)) {
    const std::string folder = pick(c.rng, c.files.folders);
    c.detail = "sequence " + folder;
    c.window.openImageSequence(QString::fromStdString(folder));
  } else {
    std::vector<std::string> images = c.files.images;
    images.push_back(pick(c.rng, c.files.hostile));
    c.detail = pick(c.rng, images);
    c.window.openImage(QString::fromStdString(c.detail));
  }
}

void export_mesh(MonkeyContext& c) {
  const std::vector<ExportFormat> formats = export_formats(ExportKind::Mesh);
  if (formats.empty()) return;
  const ExportFormat& format = pick(c.rng, formats);
  const QString path = with_extension(QString::fromStdString(folder_to_write(c) + "/mesh-" + std::to_string(uniform(c.rng, 0, 3))), format);
  c.detail = path.toStdString();
  c.window.exportMeshAs(path, random_choices(c.rng), chance(c.rng, 0.7));
}

void export_animation(MonkeyContext& c) {
  const std::vector<ExportFormat> formats = export_formats(ExportKind::Animation);
  if (formats.empty()) return;
  const ExportFormat& format = pick(c.rng, formats);
  const QString path = with_extension(QString::fromStdString(folder_to_write(c) + "/animation-" + std::to_string(uniform(c.rng, 0, 3))), format);
  const int kind = uniform(c.rng, 0, 3);
  const bool dialog = chance(c.rng, 0.7);
  const ExportChoices choices = random_choices(c.rng);
  c.detail = std::vector<std::string>{"interpolation", "latent path", "edit history", "keyframes"}[static_cast<size_t>(kind)] + " to " +
             path.toStdString();
  if (kind == 0) c.window.exportAnimationAs(path, choices, dialog);
  else if (kind == 1) c.window.exportLatentPathAs(path, choices, dialog);
  else if (kind == 2) c.window.exportEditHistoryAs(path, choices, dialog);
  else c.window.exportKeyframes(path);
}

void load_reference(MonkeyContext& c) {
  std::vector<std::string> meshes = c.files.meshes;
  meshes.push_back(pick(c.rng, c.files.hostile));
  c.detail = pick(c.rng, meshes);
  c.window.loadReference(QString::fromStdString(c.detail));
}

void cancel_work(MonkeyContext& c) {
  cancel_background_work(c.window);
  c.detail = "every background task";
}

void wait_a_while(MonkeyContext& c) {
  const int ms = uniform(c.rng, 0, 1500);
  settle(ms);
  c.detail = std::to_string(ms) + " ms";
}

void compare_bundle(MonkeyContext& c) {
  std::vector<std::string> bundles = c.files.bundles;
  bundles.push_back(pick(c.rng, c.files.hostile));
  c.detail = pick(c.rng, bundles);
  c.window.addBundleToComparison(QString::fromStdString(c.detail));
}

void open_dataset(MonkeyContext& c) {
  c.detail = pick(c.rng, c.files.folders);
  c.window.openDataset(QString::fromStdString(c.detail));
}

}  // namespace

std::vector<std::string> monkey_open_pool(const MonkeyFiles& files, const MonkeySandbox& sandbox) {
  std::vector<std::string> pool = files.bundles;
  for (const auto* list : {&files.hostile, &files.meshes, &files.images, &files.sessions}) pool.insert(pool.end(), list->begin(), list->end());
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(sandbox.good, error))
    if (entry.path().extension() == ".demea-session") pool.push_back(entry.path().string());
  return pool;
}

void cancel_background_work(MainWindow& window) {
  if (EditController* edit = window.editController()) edit->cancelSolve();
  window.cancelImageEncoding();
  for (PolledJob* job : window.findChildren<PolledJob*>())
    if (job->running()) job->cancel();
}

std::vector<MonkeyAction> monkey_actions() {
  return {
      {"menu action", 12, menu_action},
      {"toolbar button", 3, toolbar_button},
      {"panel button", 10, panel_button},
      {"panel value", 8, panel_value},
      {"latent slider", 10, latent_slider},
      {"3D view gesture", 12, view_gesture},
      {"pin or unpin", 4, pin_or_unpin},
      {"latent map", 4, latent_map},
      {"dock", 4, dock_move},
      {"resize window", 2, resize_window},
      {"undo", 6, [](MonkeyContext& c) { undo_steps(c, false); }},
      {"redo", 3, [](MonkeyContext& c) { undo_steps(c, true); }},
      {"save session", 3, save_session},
      {"open session", 3, open_session},
      {"open file", 8, open_file},
      {"open image", 2, open_image},
      {"export mesh", 3, export_mesh},
      {"export animation", 2, export_animation},
      {"load ground truth", 2, load_reference},
      {"cancel", 3, cancel_work},
      {"wait", 3, wait_a_while},
      {"compare", 1, compare_bundle},
      {"open dataset", 1, open_dataset},
  };
}

}  // namespace demea::studio
#endif
