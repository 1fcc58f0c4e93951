#pragma once
// Regenerates a model's missing test set from the provenance in its bundle
// (demea::regenerate_dataset) on a background thread. No widget: MainWindow shows the progress
// this reports in a progress dialog whose Cancel calls cancel().
#include <QString>

#include "demea/data/dataset_recipe.hpp"
#include "workers/polled_job.hpp"

namespace demea::studio {

class DatasetRegenerationJob : public PolledJob {
  Q_OBJECT
 public:
  explicit DatasetRegenerationJob(QObject* parent = nullptr) : PolledJob(parent) {}

  // Starts generating `recipe` into `dir`; refuses (returns false) while a job runs. Cancel ends
  // it with cancelled() and leaves no partial dataset; progressed(), failed(): PolledJob.
  bool start(const DatasetRecipe& recipe, const QString& dir);

 signals:
  void finished(const QString& dir);

 protected:
  QString failureMessage(const QString& message) const override;  // names the dataset folder

 private:
  QString dir_;
};

}  // namespace demea::studio
