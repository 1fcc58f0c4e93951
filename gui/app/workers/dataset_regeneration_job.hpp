#pragma once
// Regenerates a model's missing test set from the provenance in its bundle
// (demea::regenerate_dataset) on a background thread. No widget: MainWindow shows the progress
// this reports in a progress dialog whose Cancel calls cancel().
#include <QObject>
#include <QPointer>
#include <QString>
#include <QTimer>
#include <memory>

#include "async_task.hpp"
#include "demea/dataset_recipe.hpp"

namespace demea::studio {

class DatasetRegenerationJob : public QObject {
  Q_OBJECT
 public:
  explicit DatasetRegenerationJob(QObject* parent = nullptr);
  // Cancels a running job and waits until the engine has stopped at its next safe point.
  ~DatasetRegenerationJob() override;

  // Starts generating `recipe` into `dir`; refuses (returns false) while a job runs.
  bool start(const DatasetRecipe& recipe, const QString& dir);
  // Asks the job to stop; it ends with cancelled() and leaves no partial dataset.
  void cancel();
  bool running() const { return running_; }
  static constexpr int kPollMs = 100;

 signals:
  void progressed(long long done, long long total);
  void finished(const QString& dir);
  void failed(const QString& message);
  void cancelled();

 private:
  void poll();
  void end();

  std::shared_ptr<TaskProgress> progress_;
  QPointer<QThread> thread_;
  QTimer poll_timer_;
  long long seen_reports_ = -1;
  bool running_ = false;
};

}  // namespace demea::studio
