#pragma once
// An export running in the background (run_in_background with a TaskProgress) behind a progress
// dialog with Cancel: step 0 decodes the frames, step 1 writes them (demea::export_animation).
#include <QObject>
#include <QPointer>
#include <QStringList>
#include <QTimer>
#include <functional>
#include <memory>

#include "async_task.hpp"

class QProgressDialog;
class QWidget;

namespace demea::studio {

class ExportJob : public QObject {
  Q_OBJECT
 public:
  // work(progress) runs on the worker thread and returns every path written; it reports through
  // progress->progressFor(step) (0: decoding, 1: writing). Starts at once. `show_dialog` false runs
  // without a window (tests).
  ExportJob(QWidget* parent, const QString& title,
            std::function<std::vector<std::string>(TaskProgress& progress)> work, bool show_dialog = true);

  bool running() const { return running_; }
  // The progress bar's value 0..1000 as last polled (decoding is the first half, writing the second).
  int progressValue() const { return value_; }
  void cancel();

 signals:
  void finished(const QStringList& paths);
  void failed(const QString& message);
  void cancelled();

 private:
  void poll();

  std::shared_ptr<TaskProgress> progress_ = std::make_shared<TaskProgress>();
  QPointer<QProgressDialog> dialog_;
  QTimer poll_timer_;
  bool running_ = true;
  int value_ = 0;
};

}  // namespace demea::studio
