#pragma once
// What a --monkey run watches while it acts: a watchdog thread that sees the event loop blocked
// (a heartbeat timer on the GUI thread that stops beating), a handler that names the action a
// crash happened in, and snapshots of the folders no action may write to.
#include <QObject>
#include <QTimer>
#include <atomic>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace demea::studio {

// The action in progress, for the crash handler and the watchdog's reports.
void set_monkey_action(long long index, const std::string& text);

// Prints the action in progress when the program dies of SIGSEGV, SIGBUS, SIGFPE, SIGILL or
// SIGABRT, then dies of the signal as before.
void install_monkey_crash_handler(unsigned seed);

// A heartbeat every 20 ms on the GUI thread, and a thread that reports each time it stopped for
// longer than `hang_ms` (the event loop blocked), with the GUI thread's stack while blocked. Blocks longer than `fatal_ms` abort the run (the
// crash handler names the action).
class EventLoopWatchdog : public QObject {
 public:
  struct Block {
    long long action = -1;
    std::string text;
    double ms = 0;
  };
  EventLoopWatchdog(int hang_ms, int fatal_ms, QObject* parent = nullptr);
  ~EventLoopWatchdog() override;

  // The monkey's own work on the GUI thread (its checks) is not the event loop being blocked.
  void pause();
  void resume();
  // Blocks longer than hang_ms so far, and the longest block seen.
  std::vector<Block> hangs() const;
  Block longest() const;

 private:
  void watch();
  static long long now_ms();

  int hang_ms_, fatal_ms_;
  unsigned long gui_thread_ = 0;  // pthread_t
  QTimer beat_;
  std::atomic<long long> last_beat_{0};
  std::atomic<bool> paused_{false}, stop_{false};
  std::thread thread_;
  mutable std::atomic_flag lock_ = ATOMIC_FLAG_INIT;
  std::vector<Block> hangs_;
  Block longest_;
};

// Sizes and modification times of every file below some folders.
class FolderSnapshot {
 public:
  void add(const std::string& folder);  // may not exist (then its appearing is a change)
  // Paths created, changed or removed since `before`.
  std::vector<std::string> changesSince(const FolderSnapshot& before) const;
  FolderSnapshot retaken() const;  // the same folders, now

 private:
  std::vector<std::string> folders_;
  std::map<std::string, std::pair<long long, long long>> files_;  // path -> size, mtime (ns)
};

}  // namespace demea::studio
