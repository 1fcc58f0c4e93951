#include "workers/character_build_job.hpp"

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
    if (fields.size() < 3) continue;  // epoch, train_loss, val_error[, learning_rate]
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

bool CharacterBuildJob::start(const CharacterBuildRequest& request) {
  if (running()) return false;
  request_ = request;
  state_ = State{};
  loss_curve_.clear();
  curve_modified_ = QDateTime();
  started_at_ = QDateTime::currentDateTime();
  const std::string asset = request.asset.toStdString(), bundle = request.bundle.toStdString();
  const CharacterOptions options = request.options;
  return startWork<CharacterReport>(
      [asset, bundle, options](TaskProgress& progress) {
        return build_character_model(asset, bundle, options, [&progress](CharacterStage stage) {
          return progress.progressFor(static_cast<int>(stage));
        });
      },
      [this](CharacterReport report) {
        // Cancelled after the last safe point: the user asked not to have it.
        if (cancelRequested()) emit cancelled();
        else emit finished(QString::fromStdString(report.bundle), summary_of(report));
      });
}

QString CharacterBuildJob::failureMessage(const QString& message) const {
  // Engine errors name their file; anything else gets the asset's name in front.
  return message.contains(request_.asset) || message.contains(request_.bundle) ? message : request_.asset + ": " + message;
}

void CharacterBuildJob::polled(const TaskProgress::Snapshot& snapshot, bool fresh) {
  if (fresh && snapshot.step >= 0) {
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
