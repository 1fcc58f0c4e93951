#pragma once
// Progress reporting and cancellation shared by every long task (generators, training,
// evaluation). The CLI draws a terminal bar; Studio forwards the same callbacks to a dialog.
#include <atomic>
#include <chrono>
#include <functional>
#include <string>

namespace demea {

// A task reports done/total and an optional status text ("loss 0.0123"); returning false from
// the callback, or setting `cancel`, asks the task to stop at its next safe point.
struct Progress {
  std::function<bool(long long done, long long total, const std::string& status)> report;
  std::atomic<bool>* cancel = nullptr;

  // Returns false when the task should stop.
  bool update(long long done, long long total, const std::string& status = {}) const {
    if (cancel && cancel->load()) return false;
    return report ? report(done, total, status) : true;
  }
  bool cancelled() const { return cancel && cancel->load(); }
};

// Thrown by a task that stopped because it was cancelled.
struct Cancelled : std::exception {
  const char* what() const noexcept override { return "cancelled"; }
};

// A terminal progress bar on stderr: "label [#####.....] 52% 520/1000 12.3/s ETA 0:41 status",
// or with Unit::Bytes "label [#####.....] 52% 428.1/822.3 MiB 26.9 MiB/s ETA 0:14 status". A report
// with total 0 (size unknown) shows the elapsed time instead of a bar. Redraws at most 10 times a
// second on a terminal and once every 10 s into a log; prints a final line on finish().
class TerminalProgress {
 public:
  enum class Unit { Items, Bytes };
  explicit TerminalProgress(std::string label, Unit unit = Unit::Items);
  ~TerminalProgress();
  Progress progress();  // cancel is wired to SIGINT (Ctrl-C) while this object lives
  void finish(const std::string& status = {});

 private:
  bool draw(long long done, long long total, const std::string& status, bool force);
  std::string label_;
  Unit unit_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  long long last_done_ = 0, last_total_ = 0;
  bool finished_ = false;
};

}  // namespace demea
