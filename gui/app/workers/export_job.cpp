#include "workers/export_job.hpp"

#include <QProgressDialog>
#include <QWidget>

namespace demea::studio {

ExportJob::ExportJob(QWidget* parent, const QString& title,
                     std::function<std::vector<std::string>(TaskProgress& progress)> work, bool show_dialog)
    : PolledJob(parent) {
  if (show_dialog) {
    dialog_ = new QProgressDialog(title, tr("Cancel"), 0, 1000, parent);
    dialog_->setWindowTitle(title);
    dialog_->setWindowModality(Qt::WindowModal);
    dialog_->setMinimumDuration(0);
    dialog_->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog_, &QProgressDialog::canceled, this, &ExportJob::cancel);
  }
  // Connected before any caller's slots, so the dialog is gone when they run.
  connect(this, &PolledJob::failed, this, &ExportJob::closeDialog);
  connect(this, &PolledJob::cancelled, this, &ExportJob::closeDialog);
  startWork<std::vector<std::string>>(std::move(work), [this](std::vector<std::string> paths) {
    value_ = 1000;
    closeDialog();
    QStringList list;
    for (const auto& p : paths) list << QString::fromStdString(p);
    emit finished(list);
  });
}

void ExportJob::closeDialog() {
  if (dialog_) dialog_->close();
}

void ExportJob::polled(const TaskProgress::Snapshot& snapshot, bool) {
  if (snapshot.step < 0 || snapshot.total <= 0) return;
  value_ = static_cast<int>(500 * snapshot.step + 500 * snapshot.done / snapshot.total);
  if (dialog_) {
    dialog_->setValue(value_);
    if (!snapshot.status.isEmpty()) dialog_->setLabelText(snapshot.status);
  }
}

}  // namespace demea::studio
