// --soak mode of demea-studio: many slider moves, ED-node handle drags and bundle open/close
// cycles on the real main window, with the resident memory sampled after a warm-up, each sample
// once Studio's idle memory release has run; prints how far each phase's floor rose, in KiB and
// per 1000 operations, and fails when one rose by more than the jitter and faster than the limit.
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QSlider>
#include <QStandardPaths>
#include <QUndoStack>
#include <algorithm>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "workers/decode_worker.hpp"
#include "demea/data/generators.hpp"
#include "event_wait.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "memory_floor.hpp"
#include "views/mesh_view.hpp"
#include "studio_application.hpp"
#include "studio_cli.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "demea/nn/tensor_memory.hpp"
#include "editing/edit_controller.hpp"
#endif

namespace demea::studio {

namespace {

constexpr int kTimeoutMs = 60000;

// Blocks the tensor block cache has mapped, in use or free, in KiB (0 without the cache): what of
// the resident set is tensors' memory.
double tensor_blocks_kib() {
#if DEMEA_STUDIO_WITH_MODEL
  return static_cast<double>(tensor_block_stats().mapped_bytes) / 1024.0;
#else
  return 0;
#endif
}

// One phase: `warmup` operations (caches, allocator pools, LibTorch's per-thread set-up fill up),
// then `count` more with the resident memory sampled every `count / 40` of them.
struct Phase {
  std::string name;
  int warmup = 0, count = 0;
  std::vector<double> at, kib, heap_kib, block_kib;
  double seconds = 0;

  // The resident set's floor, and least-squares slopes in KiB per 1000 operations of the resident
  // set and of the heap in use.
  FloorRise floor() const { return floor_rise(at, kib); }
  FloorRise half_floor(bool second) const { return half_floor_rise(at, kib, second); }
  bool grows(double limit_kib) const { return floor_keeps_rising(at, kib, limit_kib); }
  double fitted_slope() const { return slope_per_1000(at, kib); }
  double heap_slope() const { return slope_per_1000(at, heap_kib); }
  // Runs operation(i) for i = 1 .. warmup + count, and idle() before each sample; false as soon as
  // one fails.
  bool run(const std::function<bool(int)>& operation, const std::function<bool()>& idle) {
    QElapsedTimer timer;
    timer.start();
    for (int i = 1; i <= warmup + count; ++i) {
      if (!operation(i)) return false;
      const int measured = i - warmup;
      if (measured < 0 || measured % std::max(1, count / 40) != 0) continue;
      if (!idle()) return false;
      at.push_back(measured);
      kib.push_back(resident_kib());
      heap_kib.push_back(heap_in_use_kib());
      block_kib.push_back(tensor_blocks_kib());
    }
    seconds = static_cast<double>(timer.elapsed()) / 1000;
    return true;
  }
};

void send_mouse(QWidget* widget, QEvent::Type type, const QPoint& at, Qt::MouseButtons buttons) {
  QMouseEvent event(type, QPointF(at), widget->mapToGlobal(QPointF(at)),
                    type == QEvent::MouseMove ? Qt::NoButton : Qt::LeftButton, buttons, Qt::NoModifier);
  QApplication::sendEvent(widget, &event);
}

bool decode_idle(MainWindow& window) {
  return wait_until([&] { return !window.decodeWorker() || !window.decodeWorker()->busy(); }, kTimeoutMs);
}

// A slider move, waited for until its mesh is decoded and shown. The undo history is cleared
// every 100 moves: a growing history is kept on purpose, not leaked.
bool move_slider(MainWindow& window, int i, std::mt19937& rng) {
  LatentPanel* latent = window.latentPanel();
  if (latent->size() == 0) return false;
  QSlider* slider = latent->slider(i % latent->size());
  std::uniform_int_distribution<int> position(slider->minimum(), slider->maximum());
  slider->setValue(position(rng));
  if (!decode_idle(window)) return false;
  QApplication::processEvents();
#if DEMEA_STUDIO_WITH_MODEL
  if (i % 100 == 0) window.editController()->undoStack()->clear();
#endif
  return true;
}

#if DEMEA_STUDIO_WITH_MODEL
bool edit_settled(EditController* edit) {
  const bool idle = wait_until([edit] { return !edit->busy(); }, kTimeoutMs);
  QApplication::processEvents();
  return idle;
}

// A handle drag on the highest node on screen (a fingertip of the demo hand), 30 pixels up or
// down in 6 moves like a hand's drag, solved, committed and undone again.
bool drag_handle(MainWindow& window, int i) {
  EditController* edit = window.editController();
  MeshView* view = window.view();
  if (!view->handleMode()) {
    view->setHandleMode(true);
    view->setGraphVisible(true);
    if (!edit_settled(edit)) return false;
  }
  const Vertices& nodes = view->graphNodes();
  int node = -1;
  for (int l = 0; l < nodes.rows(); ++l)
    if (view->rect().adjusted(40, 40, -40, -40).contains(view->nodeScreenPosition(l)) && (node < 0 || nodes(l, 1) > nodes(node, 1)))
      node = l;
  if (node < 0) return false;
  const QPoint from = view->nodeScreenPosition(node), to = from + QPoint(0, i % 2 ? -30 : 30);
  send_mouse(view, QEvent::MouseButtonPress, from, Qt::LeftButton);
  send_mouse(view, QEvent::MouseButtonRelease, from, Qt::NoButton);
  send_mouse(view, QEvent::MouseButtonPress, from, Qt::LeftButton);
  for (int k = 1; k <= 6; ++k) {
    send_mouse(view, QEvent::MouseMove, from + (to - from) * k / 6, Qt::LeftButton);
    QApplication::processEvents();
  }
  send_mouse(view, QEvent::MouseButtonRelease, to, Qt::NoButton);
  if (!edit_settled(edit) || edit->state().handles().size() != 1) return false;
  edit->undoStack()->undo();
  if (!edit_settled(edit)) return false;
  if (i % 100 == 0) edit->undoStack()->clear();
  return edit->state().handles().empty();
}
#endif

// Opens the bundle, waits for its first decode, and closes it by opening a plain mesh file.
bool cycle_bundle(MainWindow& window, const QString& bundle) {
  if (!window.openBundle(bundle) || !decode_idle(window)) return false;
  if (!window.openMesh(QString::fromStdString(default_hand_asset_path())) || window.hasModel()) return false;
  QApplication::processEvents();
  return true;
}

}  // namespace

int run_soak(const QString& file, int moves, double limit_kib) {
  auto* application = dynamic_cast<StudioApplication*>(QCoreApplication::instance());
  if (!application) {
    std::cerr << "--soak runs in demea-studio only\n";
    return 1;
  }
  QStandardPaths::setTestModeEnabled(true);  // the cycles' recent-file entries stay out of the user's settings
  const QString bundle = file.isEmpty() ? MainWindow::demoModelPath() : file;
  if (bundle.isEmpty() || !bundle.endsWith(".demea")) {
    std::cerr << "--soak needs a model bundle (.demea): none given and no demo model installed\n";
    return 1;
  }
  MainWindow window;
  window.setHeadless(true);
  window.resize(1100, 800);
  window.show();
  settle(300);
  if (!window.openBundle(bundle) || !decode_idle(window)) {
    std::cerr << bundle.toStdString() << ": cannot open the bundle\n";
    return 1;
  }
  // Each sample is taken once Studio has gone idle and released its free memory, as it does when
  // a user pauses: the resident set then holds what the heap holds, not what the last burst of
  // repaints scattered. The same release as a user's, after 200 ms instead of 2 s, so that 40
  // samples a phase do not add minutes.
  IdleMemoryRelease& release = application->idleMemoryRelease();
  release.setDelay(200);
  // The view first draws its full-resolution frame: after a quick one the renderer holds about
  // 20 MiB more or less, and a run of samples after quick frames read as a step of that size.
  const auto idle = [&release, &window] {
    if (!wait_until([&] { return !window.view()->lastFrameWasQuick(); }, kTimeoutMs)) return false;
    const long long before = release.releases();
    return wait_until([&] { return release.releases() > before; }, kTimeoutMs);
  };
  std::mt19937 rng(17);
  Phase sliders{"slider moves", 200, moves, {}, {}, {}, {}, 0}, drags{"handle drags", 50, std::max(1, moves / 10), {}, {}, {}, {}, 0},
      cycles{"bundle open/close cycles", 3, std::max(10, moves / 100), {}, {}, {}, {}, 0};
  bool ran = sliders.run([&](int i) { return move_slider(window, i, rng); }, idle);
  std::vector<const Phase*> phases{&sliders};
#if DEMEA_STUDIO_WITH_MODEL
  ran = ran && drags.run([&](int i) { return drag_handle(window, i); }, idle);
  phases.push_back(&drags);
#endif
  ran = ran && cycles.run([&](int) { return cycle_bundle(window, bundle); }, idle);
  phases.push_back(&cycles);
  if (!ran) {
    std::cout << "soak FAILED: an operation did not finish"
              << (window.lastError().isEmpty() ? "" : " (" + window.lastError().toStdString() + ")") << "\n";
    return 1;
  }
  bool flat = true;
  std::cout << "soak of " << bundle.toStdString() << " (limit " << limit_kib << " KiB per 1000 operations, for a floor that rose by more than "
            << kResidentJitterKib << " KiB)\n";
  for (const Phase* phase : phases) {
    const FloorRise floor = phase->floor();
    const bool grows = phase->grows(limit_kib);
    flat = flat && !grows;
    std::cout << phase->name << ": " << phase->count << " after " << phase->warmup << " to warm up (" << phase->seconds
              << " s), resident " << phase->kib.front() / 1024 << " MiB after warm-up, " << phase->kib.back() / 1024
              << " MiB at the end, floor rose " << floor.rise << " KiB, " << floor.per_1000() << " KiB per 1000 operations ("
              << phase->at.size() << " samples; halves " << phase->half_floor(false).per_1000() << " and "
              << phase->half_floor(true).per_1000() << ") " << (grows ? "TOO STEEP" : "ok") << ", least-squares slope "
              << phase->fitted_slope() << "; heap in use " << phase->heap_kib.front() / 1024 << " to "
              << phase->heap_kib.back() / 1024 << " MiB, least-squares slope " << phase->heap_slope() << " KiB per 1000\n";
    // The samples themselves: a step, a saturating curve and a steady climb can share one slope.
    std::cout << "  " << phase->name << ", operation: resident MiB / heap in use MiB / tensor blocks MiB:";
    for (size_t k = 0; k < phase->at.size(); ++k)
      std::cout << " " << phase->at[k] << ":" << phase->kib[k] / 1024 << "/" << phase->heap_kib[k] / 1024 << "/"
                << phase->block_kib[k] / 1024;
    std::cout << "\n";
  }
  std::cout << "idle memory releases: " << release.releases() << "\n" << (flat ? "soak passed\n" : "soak FAILED\n");
  return flat ? 0 : 1;
}

}  // namespace demea::studio
