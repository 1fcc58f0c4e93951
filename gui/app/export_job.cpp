#include "export_job.hpp"

#include <QProgressDialog>
#include <QWidget>

namespace demea::studio {

ExportJob::ExportJob(QWidget* parent, const QString& title,
                     std::function<std::vector<std::string>(TaskProgress& progress)> work, bool show_dialog)
    : QObject(parent) {
  if (show_dialog) {
    dialog_ = new QProgressDialog(title, tr("Cancel"), 0, 1000, parent);
    dialog_->setWindowTitle(title);
    dialog_->setWindowModality(Qt::WindowModal);
    dialog_->setMinimumDuration(0);
    dialog_->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog_, &QProgressDialog::canceled, this, &ExportJob::cancel);
  }
  connect(&poll_timer_, &QTimer::timeout, this, &ExportJob::poll);
  poll_timer_.start(100);
  const std::shared_ptr<TaskProgress> progress = progress_;
  run_in_background<std::vector<std::string>>(
      this, [progress, work = std::move(work)] { return work(*progress); },
      [this](std::vector<std::string> paths) {
        running_ = false;
        poll_timer_.stop();
        value_ = 1000;
        if (dialog_) dialog_->close();
        QStringList list;
        for (const auto& p : paths) list << QString::fromStdString(p);
        emit finished(list);
      },
      [this](const QString& message) {
        running_ = false;
        poll_timer_.stop();
        if (dialog_) dialog_->close();
        if (progress_->cancelRequested()) emit cancelled();
        else emit failed(message);
      });
}

void ExportJob::cancel() { progress_->cancel(); }

void ExportJob::poll() {
  const TaskProgress::Snapshot now = progress_->snapshot();
  if (now.step < 0 || now.total <= 0) return;
  value_ = static_cast<int>(500 * now.step + 500 * now.done / now.total);
  if (dialog_) {
    dialog_->setValue(value_);
    if (!now.status.isEmpty()) dialog_->setLabelText(now.status);
  }
}

}  // namespace demea::studio
