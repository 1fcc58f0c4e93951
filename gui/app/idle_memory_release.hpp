#pragma once
// IdleMemoryRelease: once Studio has been idle for a while after some activity (no input, no
// repaint, no background result delivered), hands the heap's free pages back to the system
// (demea::release_free_memory). Qt's window compositing copies each repaint's dirty region into
// a new image of that region's size, so a long drag leaves the heap's free blocks scattered and
// the resident set stepping up; released once the drag is over, the resident set tracks the
// memory in use (docs/reliability.md, Soak).
#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

namespace demea::studio {

class IdleMemoryRelease : public QObject {
  Q_OBJECT

 public:
  // 2 s: longer than the pauses inside a drag or a slider gesture, so a release never lands
  // between two frames (whose next allocations would fault the released pages in again).
  static constexpr int kDefaultDelayMs = 2000;

  explicit IdleMemoryRelease(QObject* parent = nullptr);

  // Something happened on the GUI thread (StudioApplication::notify calls this for every event
  // but timers'): the release waits until `delay` has passed without a call.
  void noteActivity();

  void setDelay(int milliseconds);
  int delay() const { return delay_ms_; }
  long long releases() const { return releases_; }  // how many releases have run

 signals:
  void released();

 private:
  void releaseIfIdle();

  int delay_ms_ = kDefaultDelayMs;
  long long releases_ = 0;
  QElapsedTimer since_activity_;
  QTimer timer_;
};

}  // namespace demea::studio
