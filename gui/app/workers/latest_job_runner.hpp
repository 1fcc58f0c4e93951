#pragma once
// LatestJobRunner: one background thread that always works on the newest job. submit() replaces
// a job that has not started yet (the older request is superseded) and, when asked, raises the
// cancel flag of the job that is running, which checks it at its own safe points. The decode and
// solve workers are both built on it, so Studio has one mechanism for "only the newest matters".
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace demea::studio {

class LatestJobRunner {
 public:
  // A job receives the flag that tells it to stop early (set by cancel() or a superseding submit).
  using Job = std::function<void(const std::atomic<bool>& cancelled)>;

  LatestJobRunner();
  ~LatestJobRunner();  // cancels the running job, waits for it, drops the pending one
  LatestJobRunner(const LatestJobRunner&) = delete;
  LatestJobRunner& operator=(const LatestJobRunner&) = delete;

  // Queues `job`, replacing a pending one. With interrupt_running the job in flight is asked to
  // stop too, so that the new one starts at the running job's next safe point.
  void submit(Job job, bool interrupt_running = false);
  // Drops the pending job and asks the running one to stop.
  void cancel();
  bool busy() const;
  // Blocks up to `milliseconds` until nothing is pending or running; true if idle.
  bool waitForIdle(int milliseconds) const;
  long long jobsRun() const;       // jobs that ran (completed or stopped early)
  long long jobsDropped() const;   // jobs replaced before they started

 private:
  void loop();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  mutable std::condition_variable idle_;
  std::optional<Job> pending_;
  std::shared_ptr<std::atomic<bool>> running_cancel_;  // the running job's flag, null when idle
  bool running_ = false, stop_ = false;
  long long run_ = 0, dropped_ = 0;
  std::thread thread_;
};

}  // namespace demea::studio
