#include "workers/dataset_regeneration_job.hpp"

#include <QThread>

#include "demea/error.hpp"

namespace demea::studio {

DatasetRegenerationJob::DatasetRegenerationJob(QObject* parent) : QObject(parent) {
  poll_timer_.setInterval(kPollMs);
  connect(&poll_timer_, &QTimer::timeout, this, &DatasetRegenerationJob::poll);
}

DatasetRegenerationJob::~DatasetRegenerationJob() {
  cancel();
  if (thread_) thread_->wait();
}

bool DatasetRegenerationJob::start(const DatasetRecipe& recipe, const QString& dir) {
  if (running_) return false;
  progress_ = std::make_shared<TaskProgress>();
  seen_reports_ = -1;
  running_ = true;
  poll_timer_.start();
  const std::shared_ptr<TaskProgress> progress = progress_;
  const std::string target = dir.toStdString();
  thread_ = run_in_background<bool>(
      this,
      [recipe, target, progress] {
        regenerate_dataset(recipe, target, progress->progressFor(0));
        return true;
      },
      [this, progress, dir](bool) {
        if (progress != progress_) return;
        end();
        emit finished(dir);
      },
      [this, progress, dir](const QString& message) {
        if (progress != progress_) return;
        end();
        if (progress->cancelRequested()) emit cancelled();
        else emit failed(message.contains(dir) ? message : dir + ": " + message);
      });
  return true;
}

void DatasetRegenerationJob::cancel() {
  if (running_ && progress_) progress_->cancel();
}

void DatasetRegenerationJob::end() {
  poll();
  poll_timer_.stop();
  running_ = false;
}

void DatasetRegenerationJob::poll() {
  if (!progress_) return;
  const TaskProgress::Snapshot snapshot = progress_->snapshot();
  if (snapshot.reports == seen_reports_) return;
  seen_reports_ = snapshot.reports;
  emit progressed(snapshot.done, snapshot.total);
}

}  // namespace demea::studio
