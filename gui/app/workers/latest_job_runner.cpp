#include "latest_job_runner.hpp"

#include <chrono>

namespace demea::studio {

LatestJobRunner::LatestJobRunner() { thread_ = std::thread([this] { loop(); }); }

LatestJobRunner::~LatestJobRunner() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    pending_.reset();
    if (running_cancel_) running_cancel_->store(true);
  }
  wake_.notify_all();
  thread_.join();
}

void LatestJobRunner::submit(Job job, bool interrupt_running) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_) ++dropped_;
    pending_.emplace(std::move(job));
    if (interrupt_running && running_cancel_) running_cancel_->store(true);
  }
  wake_.notify_one();
}

void LatestJobRunner::cancel() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending_) ++dropped_;
  pending_.reset();
  if (running_cancel_) running_cancel_->store(true);
  if (!running_) idle_.notify_all();
}

bool LatestJobRunner::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || pending_.has_value();
}

bool LatestJobRunner::waitForIdle(int milliseconds) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_.wait_for(lock, std::chrono::milliseconds(milliseconds),
                        [this] { return !running_ && !pending_.has_value(); });
}

long long LatestJobRunner::jobsRun() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return run_;
}

long long LatestJobRunner::jobsDropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

void LatestJobRunner::loop() {
  for (;;) {
    Job job;
    std::shared_ptr<std::atomic<bool>> cancelled;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
      if (stop_) return;
      job = std::move(*pending_);
      pending_.reset();
      running_ = true;
      cancelled = running_cancel_ = std::make_shared<std::atomic<bool>>(false);
    }
    job(*cancelled);  // jobs report their own errors
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      running_cancel_.reset();
      ++run_;
    }
    idle_.notify_all();
  }
}

}  // namespace demea::studio
