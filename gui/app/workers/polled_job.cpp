#include "workers/polled_job.hpp"

namespace demea::studio {

PolledJob::PolledJob(QObject* parent) : QObject(parent) {
  poll_timer_.setInterval(kPollMs);
  connect(&poll_timer_, &QTimer::timeout, this, &PolledJob::poll);
}

PolledJob::~PolledJob() {
  cancel();
  if (thread_) thread_->wait();
}

void PolledJob::cancel() {
  if (running_ && progress_) progress_->cancel();
}

bool PolledJob::end(const std::shared_ptr<TaskProgress>& progress) {
  if (progress != progress_) return false;
  poll();
  poll_timer_.stop();
  running_ = false;
  return true;
}

void PolledJob::poll() {
  if (!progress_) return;
  const TaskProgress::Snapshot snapshot = progress_->snapshot();
  const bool fresh = snapshot.reports != seen_reports_;
  seen_reports_ = snapshot.reports;
  polled(snapshot, fresh);
}

void PolledJob::polled(const TaskProgress::Snapshot& snapshot, bool fresh) {
  if (fresh) emit progressed(snapshot.done, snapshot.total);
}

}  // namespace demea::studio
