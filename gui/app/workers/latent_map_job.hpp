#pragma once
// LatentMapJob: encodes a dataset's training and test samples with the open model on a
// background thread (run_in_background with a TaskProgress), measures each sample's
// reconstruction error, and fits the latent map (demea::LatentMap). No widget: the latent map
// panel shows its progress and Cancel. Needs the engine's model library.
#include <QObject>
#include <QPointer>
#include <QStringList>
#include <QTimer>
#include <memory>

#include "async_task.hpp"
#include "demea/dataset.hpp"
#include "demea/latent_map.hpp"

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

class LatentMapJob : public QObject {
  Q_OBJECT
 public:
  static constexpr int kBatch = 32, kPollMs = 100;
  explicit LatentMapJob(QObject* parent = nullptr);
  ~LatentMapJob() override;  // cancels and waits for the worker

  // Starts encoding every sample of the dataset in `dataset_dir` (at most `max_samples`, evenly
  // chosen); refuses (false) while a job runs.
  bool start(std::shared_ptr<const ModelSession> session, const QString& dataset_dir, long long max_samples);
  void cancel();
  bool running() const { return running_; }

 signals:
  void progressed(long long done, long long total);
  void finished(const demea::studio::LatentMapData& data);
  void failed(const QString& message);
  void cancelled();

 private:
  void poll();

  std::shared_ptr<TaskProgress> progress_;
  QPointer<QThread> thread_;
  QTimer poll_timer_;
  bool running_ = false;
};

}  // namespace demea::studio
