#pragma once
// LatentMapJob: encodes a dataset's training and test samples with the open model on a
// background thread (a PolledJob), measures each sample's
// reconstruction error, and fits the latent map (demea::LatentMap). No widget: the latent map
// panel shows its progress and Cancel. Needs the engine's model library.
#include <QStringList>
#include <memory>

#include "demea/data/dataset.hpp"
#include "demea/core/latent_map.hpp"
#include "workers/polled_job.hpp"

namespace demea::studio {

class ModelSession;

struct LatentMapSample {
  bool test = false;
  long long index = 0;  // into its split
  int identity = 0, clip = 0, frame = 0;  // identity and clip: indices into LatentMapData's name lists
  double error = 0;  // mean per-vertex reconstruction error, in the model's units
};

struct LatentMapData {
  std::shared_ptr<const LatentMap> map;
  std::vector<LatentMapSample> samples;  // one per map sample
  QStringList identities, clips;
  QString units;
  // "test 12: alice / fist, frame 3 (error 0.41 mm)"
  QString label(int sample) const;
};

// Fits the map to `latents` and names the samples' identities and clips from `labels` (one per
// latent; empty names become "unknown"). Throws demea::Error for bad latents.
LatentMapData make_latent_map_data(const std::vector<Latent>& latents, std::vector<LatentMapSample> samples,
                                   const std::vector<SampleLabel>& labels, const QString& units);

class LatentMapJob : public PolledJob {
  Q_OBJECT
 public:
  static constexpr int kBatch = 32;
  explicit LatentMapJob(QObject* parent = nullptr) : PolledJob(parent) {}

  // Starts encoding every sample of the dataset in `dataset_dir` (at most `max_samples`, evenly
  // chosen); refuses (false) while a job runs. Progress, Cancel, failed() and cancelled(): PolledJob.
  bool start(std::shared_ptr<const ModelSession> session, const QString& dataset_dir, long long max_samples);

 signals:
  void finished(const demea::studio::LatentMapData& data);
};

}  // namespace demea::studio
