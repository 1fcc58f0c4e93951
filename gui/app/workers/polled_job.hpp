#pragma once
// PolledJob: the life of one background task of a job object (LatentMapJob, ImageEncodeJob,
// DatasetRegenerationJob, CharacterBuildJob, ExportJob): run_in_background with a TaskProgress
// that a timer polls into polled() (by default progressed()), Cancel, and the end reported once,
// only for the newest start: the subclass's result, failed() or cancelled().
#include <QObject>
#include <QPointer>
#include <QThread>
#include <QTimer>
#include <functional>
#include <memory>

#include "workers/async_task.hpp"

namespace demea::studio {

class PolledJob : public QObject {
  Q_OBJECT
 public:
  static constexpr int kPollMs = 100;
  explicit PolledJob(QObject* parent = nullptr);
  ~PolledJob() override;  // cancels and waits for the worker

  void cancel();
  bool running() const { return running_; }
  bool cancelRequested() const { return progress_ && progress_->cancelRequested(); }

 signals:
  void progressed(long long done, long long total);
  void failed(const QString& message);
  void cancelled();

 protected:
  // Runs work(progress) on a worker thread and done(result) on the GUI thread; refuses (false)
  // while a job runs. An exception becomes failed(), or cancelled() once Cancel was asked.
  template <class Result>
  bool startWork(std::function<Result(TaskProgress&)> work, std::function<void(Result)> done) {
    if (running_) return false;
    progress_ = std::make_shared<TaskProgress>();
    seen_reports_ = -1;
    running_ = true;
    poll_timer_.start();
    const std::shared_ptr<TaskProgress> progress = progress_;
    thread_ = run_in_background<Result>(
        this, [work = std::move(work), progress] { return work(*progress); },
        [this, progress, done = std::move(done)](Result result) {
          if (end(progress)) done(std::move(result));
        },
        [this, progress](const QString& message) {
          if (!end(progress)) return;
          if (progress->cancelRequested()) emit cancelled();
          else emit failed(failureMessage(message));
        });
    return true;
  }

  // On the GUI thread every kPollMs while the job runs and once more as it ends, with the worker's
  // latest report; `fresh` when it reported anything since the previous call. By default a fresh
  // report becomes progressed().
  virtual void polled(const TaskProgress::Snapshot& snapshot, bool fresh);
  // What failed() says of the worker's error `message`; by default the message as thrown.
  virtual QString failureMessage(const QString& message) const { return message; }

 private:
  bool end(const std::shared_ptr<TaskProgress>& progress);  // false for an older start's end
  void poll();

  std::shared_ptr<TaskProgress> progress_;
  QPointer<QThread> thread_;
  QTimer poll_timer_;
  long long seen_reports_ = -1;
  bool running_ = false;
};

}  // namespace demea::studio
