#pragma once
// File > New model from character: runs the engine's demea::build_character_model (pose the rig,
// check the dataset, build the template, train, evaluate) in the background and reports what it
// does. No widget: the dialog gathers the options and shows what this reports.
#include <QDateTime>
#include <QString>
#include <vector>

#include "demea/pipeline/character.hpp"
#include "workers/polled_job.hpp"

namespace demea::studio {

struct CharacterBuildRequest {
  QString asset;   // a rigged asset Assimp reads
  QString bundle;  // the .demea file to write
  CharacterOptions options;
};

// One row of the loss curve the training writes after every epoch (demea::loss_curve_path).
struct LossCurvePoint {
  int epoch = 0;
  double train_loss = 0, val_error = 0;
};
// Reads the CSV "epoch,train_loss,val_error"; rows that do not parse are skipped, a missing file
// is an empty curve.
std::vector<LossCurvePoint> read_loss_curve(const QString& path);

// Where a new bundle for `asset` goes unless the user says otherwise: beside the asset when that
// folder is writable, else in the user's documents folder; named after the asset.
QString default_bundle_path(const QString& asset);

class CharacterBuildJob : public PolledJob {
  Q_OBJECT
 public:
  struct State {
    bool started = false;  // false until the first stage begins
    CharacterStage stage = CharacterStage::Poses;
    long long done = 0, total = 0;
    QString status;
  };

  explicit CharacterBuildJob(QObject* parent = nullptr) : PolledJob(parent) {}

  // Starts the build; refuses (returns false) while one runs. Cancel ends it with cancelled(),
  // failed(): PolledJob.
  bool start(const CharacterBuildRequest& request);
  const CharacterBuildRequest& request() const { return request_; }
  State state() const { return state_; }
  // The training's loss curve of this run so far (one point per finished epoch).
  const std::vector<LossCurvePoint>& lossCurve() const { return loss_curve_; }

 signals:
  void stateChanged();
  void lossCurveChanged();
  // The bundle is written; `summary` is one line about the template, training and test error.
  void finished(const QString& bundle, const QString& summary);

 protected:
  void polled(const TaskProgress::Snapshot& snapshot, bool fresh) override;  // the stage and the loss curve
  QString failureMessage(const QString& message) const override;           // names the asset

 private:
  CharacterBuildRequest request_;
  State state_;
  std::vector<LossCurvePoint> loss_curve_;
  QDateTime started_at_, curve_modified_;
};

}  // namespace demea::studio
