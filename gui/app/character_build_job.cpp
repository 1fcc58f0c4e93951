#include "character_build_job.hpp"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QStandardPaths>
#include <QTextStream>

namespace demea::studio {

namespace {

QString summary_of(const CharacterReport& report) {
  const nlohmann::json& t = report.template_summary;
  const nlohmann::json& e = report.training.test_errors;
  return QObject::tr("%1 vertices, %2 parts, %3 graph nodes; %4 epochs, final loss %5; test error mean %6 %7, max %8 %7")
      .arg(t.value("vertices", 0))
      .arg(t.value("parts", 0))
      .arg(t.value("graph_nodes", 0))
      .arg(report.training.epochs_run)
      .arg(report.training.final_train_loss, 0, 'g', 4)
      .arg(e.value("mean", 0.0), 0, 'g', 4)
      .arg(QString::fromStdString(e.value("units", std::string())))
      .arg(e.value("max", 0.0), 0, 'g', 4);
}

}  // namespace

std::vector<LossCurvePoint> read_loss_curve(const QString& path) {
  std::vector<LossCurvePoint> curve;
  QFile file(path);
  if (!file.open(QIODevice::ReadOnly | QIODevice::Text)) return curve;
  QTextStream in(&file);
  while (!in.atEnd()) {
    const QStringList fields = in.readLine().split(',');
    if (fields.size() != 3) continue;
    bool ok_epoch = false, ok_loss = false, ok_val = false;
    LossCurvePoint point;
    point.epoch = fields[0].toInt(&ok_epoch);
    point.train_loss = fields[1].toDouble(&ok_loss);
    point.val_error = fields[2].toDouble(&ok_val);
    if (ok_epoch && ok_loss && ok_val) curve.push_back(point);  // the header does not parse
  }
  return curve;
}

QString default_bundle_path(const QString& asset) {
  const QFileInfo info(asset);
  const QString name = info.completeBaseName().isEmpty() ? QString("character") : info.completeBaseName();
  const QFileInfo folder(info.absolutePath());
  const QString dir = folder.isDir() && folder.isWritable()
                          ? folder.absoluteFilePath()
                          : QStandardPaths::writableLocation(QStandardPaths::DocumentsLocation);
  return QDir(dir).filePath(name + ".demea");
}

CharacterBuildJob::CharacterBuildJob(QObject* parent) : QObject(parent) {
  poll_timer_.setInterval(kPollMs);
  connect(&poll_timer_, &QTimer::timeout, this, &CharacterBuildJob::poll);
}

CharacterBuildJob::~CharacterBuildJob() {
  cancel();
  if (thread_) thread_->wait();
}

bool CharacterBuildJob::start(const CharacterBuildRequest& request) {
  if (running_) return false;
  request_ = request;
  progress_ = std::make_shared<TaskProgress>();
  state_ = State{};
  seen_reports_ = -1;
  loss_curve_.clear();
  curve_modified_ = QDateTime();
  started_at_ = QDateTime::currentDateTime();
  running_ = true;
  poll_timer_.start();

  const std::string asset = request.asset.toStdString(), bundle = request.bundle.toStdString();
  const CharacterOptions options = request.options;
  const std::shared_ptr<TaskProgress> progress = progress_;
  thread_ = run_in_background<CharacterReport>(
      this,
      [asset, bundle, options, progress] {
        return build_character_model(asset, bundle, options, [progress](CharacterStage stage) {
          return progress->progressFor(static_cast<int>(stage));
        });
      },
      [this, progress](CharacterReport report) {
        if (progress != progress_) return;
        end();
        // Cancelled after the last safe point: the user asked not to have it.
        if (progress->cancelRequested()) {
          emit cancelled();
          return;
        }
        emit finished(QString::fromStdString(report.bundle), summary_of(report));
      },
      [this, progress](const QString& message) {
        if (progress != progress_) return;
        end();
        if (progress->cancelRequested()) {
          emit cancelled();
          return;
        }
        // Engine errors name their file; anything else gets the asset's name in front.
        emit failed(message.contains(request_.asset) || message.contains(request_.bundle)
                        ? message
                        : request_.asset + ": " + message);
      });
  return true;
}

void CharacterBuildJob::cancel() {
  if (running_ && progress_) progress_->cancel();
}

void CharacterBuildJob::end() {
  poll();  // the last stage and loss curve as the worker left them
  poll_timer_.stop();
  running_ = false;
}

void CharacterBuildJob::poll() {
  if (!progress_) return;
  const TaskProgress::Snapshot snapshot = progress_->snapshot();
  if (snapshot.reports != seen_reports_ && snapshot.step >= 0) {
    seen_reports_ = snapshot.reports;
    state_.started = true;
    state_.stage = static_cast<CharacterStage>(snapshot.step);
    state_.done = snapshot.done;
    state_.total = snapshot.total;
    state_.status = snapshot.status;
    emit stateChanged();
  }
  // The training rewrites the curve after every epoch; a file older than this run is another
  // run's, unless this run resumes that one.
  const QFileInfo curve(QString::fromStdString(loss_curve_path(request_.bundle.toStdString())));
  if (!curve.exists()) return;
  const QDateTime modified = curve.lastModified();
  if (modified == curve_modified_) return;
  if (!request_.options.resume && modified < started_at_) return;
  curve_modified_ = modified;
  loss_curve_ = read_loss_curve(curve.filePath());
  emit lossCurveChanged();
}

}  // namespace demea::studio
