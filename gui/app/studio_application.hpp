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

  // The --monkey mode: an exception that escapes an event handler (whose effect Qt leaves
  // undefined) is caught here, counted and printed with the receiver's class, instead of ending the
  // program, so that the run can name the action that threw.
  void setCatchExceptions(bool on) { catch_exceptions_ = on; }
  long long uncaughtExceptions() const { return uncaught_; }

 private:
  bool deliver(QObject* receiver, QEvent* event);
  bool catch_exceptions_ = false;
  long long uncaught_ = 0;
  bool timing_ = false;
  int depth_ = 0;  // nesting of notify on the UI thread; only the outermost delivery counts
  double longest_ms_ = 0;
  QElapsedTimer clock_;
  IdleMemoryRelease idle_release_;
};

}  // namespace demea::studio
