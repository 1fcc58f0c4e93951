#pragma once
// An export running in the background (a PolledJob) behind a progress dialog with Cancel: step 0
// decodes the frames, step 1 writes them (demea::export_animation).
#include <QPointer>
#include <QStringList>
#include <functional>
#include <string>
#include <vector>

#include "workers/polled_job.hpp"

class QProgressDialog;
class QWidget;

namespace demea::studio {

class ExportJob : public PolledJob {
  Q_OBJECT
 public:
  // work(progress) runs on the worker thread and returns every path written; it reports through
  // progress.progressFor(step) (0: decoding, 1: writing). Starts at once. `show_dialog` false runs
  // without a window (tests). failed() and cancelled(): PolledJob.
  ExportJob(QWidget* parent, const QString& title,
            std::function<std::vector<std::string>(TaskProgress& progress)> work, bool show_dialog = true);

  // The progress bar's value 0..1000 as last polled (decoding is the first half, writing the second).
  int progressValue() const { return value_; }

 signals:
  void finished(const QStringList& paths);

 protected:
  void polled(const TaskProgress::Snapshot& snapshot, bool fresh) override;  // the dialog's bar and label

 private:
  void closeDialog();

  QPointer<QProgressDialog> dialog_;
  int value_ = 0;
};

}  // namespace demea::studio
