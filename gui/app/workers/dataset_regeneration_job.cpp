#include "workers/dataset_regeneration_job.hpp"

namespace demea::studio {

bool DatasetRegenerationJob::start(const DatasetRecipe& recipe, const QString& dir) {
  if (running()) return false;
  dir_ = dir;
  const std::string target = dir.toStdString();
  return startWork<bool>(
      [recipe, target](TaskProgress& progress) {
        regenerate_dataset(recipe, target, progress.progressFor(0));
        return true;
      },
      [this, dir](bool) { emit finished(dir); });
}

QString DatasetRegenerationJob::failureMessage(const QString& message) const {
  return message.contains(dir_) ? message : dir_ + ": " + message;
}

}  // namespace demea::studio
