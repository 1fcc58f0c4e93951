#pragma once
// File > New model from character: runs the engine's demea::build_character_model (pose the rig,
// check the dataset, build the template, train, evaluate) in the background and reports what it
// does. No widget: the dialog gathers the options and shows what this reports.
#include <QDateTime>
#include <QObject>
#include <QPointer>
#include <QString>
#include <QTimer>
#include <memory>
#include <vector>

#include "async_task.hpp"
#include "demea/character.hpp"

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

class CharacterBuildJob : public QObject {
  Q_OBJECT
 public:
  struct State {
    bool started = false;  // false until the first stage begins
    CharacterStage stage = CharacterStage::Poses;
    long long done = 0, total = 0;
    QString status;
  };

  explicit CharacterBuildJob(QObject* parent = nullptr);
  // Cancels a running build and waits until the engine has stopped at its next safe point.
  ~CharacterBuildJob() override;

  // Starts the build; refuses (returns false) while one runs.
  bool start(const CharacterBuildRequest& request);
  // Asks the build to stop; it ends with cancelled().
  void cancel();
  bool running() const { return running_; }
  bool cancelRequested() const { return progress_ && progress_->cancelRequested(); }
  const CharacterBuildRequest& request() const { return request_; }
  State state() const { return state_; }
  // The training's loss curve of this run so far (one point per finished epoch).
  const std::vector<LossCurvePoint>& lossCurve() const { return loss_curve_; }
  // How often the job looks at the worker's progress and the loss curve file.
  static constexpr int kPollMs = 100;

 signals:
  void stateChanged();
  void lossCurveChanged();
  // The bundle is written; `summary` is one line about the template, training and test error.
  void finished(const QString& bundle, const QString& summary);
  void failed(const QString& message);
  void cancelled();

 private:
  void poll();
  void end();

  CharacterBuildRequest request_;
  std::shared_ptr<TaskProgress> progress_;
  QPointer<QThread> thread_;
  QTimer poll_timer_;
  State state_;
  long long seen_reports_ = -1;
  std::vector<LossCurvePoint> loss_curve_;
  QDateTime started_at_, curve_modified_;
  bool running_ = false;
};

}  // namespace demea::studio
