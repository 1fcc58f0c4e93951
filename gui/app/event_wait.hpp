#pragma once
// Waiting on the GUI thread for the --selftest and --soak modes: the event loop keeps running.
#include <QApplication>
#include <QElapsedTimer>
#include <functional>

namespace demea::studio {

// Processes events until `done` holds or `ms` pass; returns done().
inline bool wait_until(const std::function<bool()>& done, int ms) {
  QElapsedTimer timer;
  timer.start();
  while (!done() && timer.elapsed() < ms) QApplication::processEvents(QEventLoop::AllEvents, 5);
  return done();
}

inline void settle(int ms) { wait_until([] { return false; }, ms); }

}  // namespace demea::studio
