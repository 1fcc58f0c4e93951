#pragma once
// Runs engine work (encoding, batch decoding, evaluation, export, building a model) on its own
// thread so that the UI thread never waits for the model. The result or the error message comes
// back on the GUI thread, and only while `context` still exists. A task that reports progress or
// can be cancelled shares a TaskProgress with the GUI thread, which polls it.
#include <QApplication>
#include <QPointer>
#include <QString>
#include <QThread>
#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "demea/core/progress.hpp"

namespace demea::studio {

// How many run_in_background tasks are still running (the --monkey mode waits for none before its
// checks).
inline std::atomic<int>& background_tasks_running() {
  static std::atomic<int> running{0};
  return running;
}

// Returns the worker thread, which deletes itself when it finishes (hold it in a QPointer to wait
// for it).
template <class Result>
QThread* run_in_background(QObject* context, std::function<Result()> work, std::function<void(Result)> done,
                           std::function<void(const QString&)> failed) {
  QPointer<QObject> guard(context);
  ++background_tasks_running();
  QThread* thread = QThread::create([guard, work = std::move(work), done = std::move(done),
                                     failed = std::move(failed)] {
    struct Finished {
      ~Finished() { --background_tasks_running(); }
    } finished;
    try {
      auto result = std::make_shared<Result>(work());
      QMetaObject::invokeMethod(qApp, [guard, done, result] { if (guard) done(std::move(*result)); });
    } catch (const std::exception& e) {
      const QString message = QString::fromStdString(e.what());
      QMetaObject::invokeMethod(qApp, [guard, failed, message] { if (guard) failed(message); });
    }
  });
  QObject::connect(thread, &QThread::finished, thread, &QObject::deleteLater);
  thread->start();
  return thread;
}

// Where a background task stands, written by the worker through the demea::Progress objects it
// hands to the engine and read by the GUI thread from a timer (so reports never flood the event
// queue). Cancelling makes every Progress from here ask the engine to stop at its next safe point.
class TaskProgress {
 public:
  struct Snapshot {
    int step = -1;  // the caller's numbering of its steps (say, the stages of a pipeline); -1 before the first
    long long done = 0, total = 0;
    QString status;
    long long reports = 0;  // grows with every report, so a poll can tell whether anything changed
  };

  // A Progress for step `step`; handing it out marks the step as begun. It must not outlive this.
  demea::Progress progressFor(int step) {
    {
      const std::lock_guard lock(mutex_);
      latest_.step = step;
      latest_.done = latest_.total = 0;
      latest_.status.clear();
      ++latest_.reports;
    }
    demea::Progress progress;
    progress.cancel = &cancel_;
    progress.report = [this, step](long long done, long long total, const std::string& status) {
      const std::lock_guard lock(mutex_);
      latest_.step = step;
      latest_.done = done;
      latest_.total = total;
      latest_.status = QString::fromStdString(status);
      ++latest_.reports;
      return true;
    };
    return progress;
  }

  Snapshot snapshot() const {
    const std::lock_guard lock(mutex_);
    return latest_;
  }
  void cancel() { cancel_.store(true); }
  bool cancelRequested() const { return cancel_.load(); }

 private:
  mutable std::mutex mutex_;
  Snapshot latest_;
  std::atomic<bool> cancel_{false};
};

}  // namespace demea::studio
