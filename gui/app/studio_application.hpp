#pragma once
// StudioApplication: the QApplication of demea-studio. It can time how long the UI thread spends
// in each outermost event delivery, which is how long the event loop is blocked: no other event
// (a click, a key, a repaint) can be handled meanwhile. --bench reports the longest one. Every
// event but a timer's also counts as activity for the idle memory release.
#include <QApplication>
#include <QElapsedTimer>

#include "idle_memory_release.hpp"

namespace demea::studio {

class StudioApplication : public QApplication {
 public:
  using QApplication::QApplication;
  bool notify(QObject* receiver, QEvent* event) override;

  void startEventTiming();                  // resets the longest delivery and starts timing
  double longestEventMilliseconds() const;  // since startEventTiming()

  IdleMemoryRelease& idleMemoryRelease() { return idle_release_; }

 private:
  bool timing_ = false;
  int depth_ = 0;  // nesting of notify on the UI thread; only the outermost delivery counts
  double longest_ms_ = 0;
  QElapsedTimer clock_;
  IdleMemoryRelease idle_release_;
};

}  // namespace demea::studio
