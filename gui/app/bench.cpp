// --bench mode of demea-studio: slider-to-screen latency and event-loop blocking while decoding.
#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QSlider>
#include <QTimer>
#include <algorithm>
#include <iostream>
#include <random>
#include <vector>

#include "workers/decode_worker.hpp"
#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#include "studio_application.hpp"
#include "studio_cli.hpp"

namespace demea::studio {

namespace {

constexpr double kLatencyGoalMs = 30, kBlockGoalMs = 50;
constexpr int kGapTimerMs = 5;

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto k = static_cast<size_t>(std::clamp(p * static_cast<double>(values.size() - 1) + 0.5, 0.0,
                                                static_cast<double>(values.size() - 1)));
  return values[k];
}

// Longest interval between two ticks of a 5 ms timer. Qt's glib dispatcher runs timers at idle
// priority after firing them until posted events were handled, so under a stream of moves this
// spans several of them; the event loop's blocking is measured per event (StudioApplication).
struct GapMonitor {
  QTimer timer;
  QElapsedTimer clock;
  double last = 0, max_gap = 0;
  int move = 0, max_gap_move = -1;  // the slider move during which the longest gap ended
  GapMonitor() {
    timer.setTimerType(Qt::PreciseTimer);
    timer.setInterval(kGapTimerMs);
    QObject::connect(&timer, &QTimer::timeout, [this] {
      const double now = static_cast<double>(clock.nsecsElapsed()) / 1e6;
      if (now - last > max_gap) max_gap = now - last, max_gap_move = move;
      last = now;
    });
  }
  void start() {
    clock.start();
    last = 0;
    max_gap = 0;
    max_gap_move = -1;
    timer.start();
  }
};

}  // namespace

int run_bench(const QString& bundle, int moves) {
  MainWindow window;
  window.setHeadless(true);
  window.resize(1400, 900);
  window.show();
  if (!window.openBundle(bundle)) return 1;
  LatentPanel* latent = window.latentPanel();
  MeshView* view = window.view();
  if (latent->size() == 0) return 1;
  QEventLoop settle;
  QTimer::singleShot(500, &settle, &QEventLoop::quit);
  settle.exec();

  std::vector<double> latencies, decodes, paints, swaps;
  // Where a move's time goes: until the decoded mesh reaches the UI thread, until the render
  // starts, the render (VTK and the blit), its swap, and from the swap until the loop returns.
  std::vector<double> to_decoded, to_paint, after_paint;
  double decoded_at = 0, painted_at = 0;
  QElapsedTimer clock;
  bool decoded = false, painted = false;
  QEventLoop frame_loop;
  QObject::connect(window.decodeWorker(), &DecodeWorker::decoded, &window,
                   [&](const Vertices&, const std::vector<float>&, long long, double ms) {
                     decoded = true;
                     decoded_at = static_cast<double>(clock.nsecsElapsed()) / 1e6;
                     decodes.push_back(ms);
                   });
  QObject::connect(view, &VtkGlWidget::framePainted, &frame_loop, [&] {
    if (!decoded) return;
    paints.push_back(view->lastPaintMilliseconds());
    swaps.push_back(view->lastSwapMilliseconds());
    painted_at = static_cast<double>(clock.nsecsElapsed()) / 1e6;
    painted = true;
    frame_loop.quit();
  });
  std::mt19937 rng(7);
  GapMonitor gaps;
  gaps.start();
  auto* application = dynamic_cast<StudioApplication*>(QCoreApplication::instance());
  if (application) application->startEventTiming();
  int missed = 0;
  for (int i = 0; i < moves; ++i) {
    gaps.move = i;
    QSlider* slider = latent->slider(i % latent->size());
    std::uniform_int_distribution<int> position(slider->minimum(), slider->maximum());
    int value = position(rng);
    if (value == slider->value()) value = (value + slider->maximum() / 2) % (slider->maximum() + 1);
    decoded = painted = false;
    QTimer timeout;
    timeout.setSingleShot(true);
    QObject::connect(&timeout, &QTimer::timeout, &frame_loop, [&] { ++missed; frame_loop.quit(); });
    timeout.start(5000);
    // The move arrives from outside the posted-event queue, like the next input event of a drag
    // (from the X connection): the event loop turns, and the 5 ms timer can tick, between two
    // moves. (A 0 ms single shot is a posted event, handled before any timer.)
    QTimer::singleShot(1, Qt::PreciseTimer, slider, [&, slider, value] {
      clock.start();
      slider->setValue(value);  // what a user's drag does: valueChanged -> latent -> decode request
    });
    frame_loop.exec();
    if (!painted) continue;
    latencies.push_back(static_cast<double>(clock.nsecsElapsed()) / 1e6);
    to_decoded.push_back(decoded_at);
    to_paint.push_back(painted_at - paints.back() - swaps.back() - decoded_at);
    after_paint.push_back(latencies.back() - painted_at);
  }
  gaps.move = moves;  // the settle phase
  // After the last move the view settles to a full-resolution frame.
  QElapsedTimer settle_clock;
  settle_clock.start();
  double settle_ms = -1;
  {
    QEventLoop settle_loop;
    const auto connection = QObject::connect(view, &VtkGlWidget::framePainted, &settle_loop, [&] {
      if (!view->lastFrameWasQuick()) {
        settle_ms = static_cast<double>(settle_clock.nsecsElapsed()) / 1e6;
        settle_loop.quit();
      }
    });
    QTimer::singleShot(5000, &settle_loop, &QEventLoop::quit);
    if (view->lastFrameWasQuick()) settle_loop.exec();
    else settle_ms = 0;
    QObject::disconnect(connection);
  }
  gaps.timer.stop();
  const double median = percentile(latencies, 0.5), p95 = percentile(latencies, 0.95);
  const double longest_event = application ? application->longestEventMilliseconds() : -1;
  std::cout << "bundle " << bundle.toStdString() << " (" << view->vertexCount() << " vertices, latent "
            << latent->size() << ")\n"
            << "slider move -> new frame on screen over " << latencies.size() << " moves: median " << median
            << " ms, p95 " << p95 << " ms, max " << percentile(latencies, 1.0) << " ms\n"
            << "decode alone: median " << percentile(decodes, 0.5) << " ms, p95 " << percentile(decodes, 0.95) << " ms\n"
            << "render (VTK render + blit on the UI thread): median " << percentile(paints, 0.5) << " ms, p95 "
            << percentile(paints, 0.95) << " ms\n"
            << "a move's parts (medians): slider to decoded mesh on the UI thread " << percentile(to_decoded, 0.5)
            << " ms, then until the render starts " << percentile(to_paint, 0.5) << " ms, render "
            << percentile(paints, 0.5) << " ms, swap " << percentile(swaps, 0.5)
            << " ms, then until the event loop returns " << percentile(after_paint, 0.5) << " ms\n"
            << "frames during the drag at " << view->quickScale() << " of the resolution per axis; the "
            << "full-resolution frame followed " << settle_ms << " ms after the last move (settle "
            << VtkGlWidget::kSettleMs << " ms)\n"
            << "longest event delivery on the UI thread (the event loop blocked): " << longest_event << " ms\n"
            << "longest gap of a 5 ms timer: " << gaps.max_gap << " ms (during move " << gaps.max_gap_move << " of "
            << moves << "; timers wait while other events flow, so this spans consecutive moves)\n"
            << "goals: median < " << kLatencyGoalMs << " ms " << (median < kLatencyGoalMs ? "met" : "MISSED")
            << ", event loop never blocked > " << kBlockGoalMs << " ms "
            << (longest_event >= 0 && longest_event <= kBlockGoalMs ? "met" : "MISSED") << "\n";
  if (missed) std::cout << missed << " moves produced no frame within 5 s\n";
  return missed == 0 ? 0 : 1;
}

}  // namespace demea::studio
