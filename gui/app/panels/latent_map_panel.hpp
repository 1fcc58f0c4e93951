#pragma once
// LatentMapPanel: the Latent map dock. The open dataset's training and test latents on a PCA map
// (LatentMapView), coloured by identity, clip, split or reconstruction error; hovering shows a
// sample's label and thumbnail, a click decodes that sample, a drag over the map decodes the
// latent under the cursor (LatentMap::unproject), a drawn path becomes an animation through the
// sequence export, and the current latent's nearest samples are listed. Encoding runs in a
// LatentMapJob, thumbnails on a LatestJobRunner: nothing here waits for the model.
#include <QElapsedTimer>
#include <QHash>
#include <QImage>
#include <QWidget>
#include <memory>
#include <optional>

#include "workers/latent_map_job.hpp"
#include "workers/latest_job_runner.hpp"

class QComboBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTreeWidget;

namespace demea::studio {

class LatentMapView;

class LatentMapPanel : public QWidget {
  Q_OBJECT
 public:
  enum class Coloring { Identity, Clip, Split, Error };
  static constexpr int kNeighbours = 8, kThumbnailPixels = 96, kCachedThumbnails = 512;

  explicit LatentMapPanel(QWidget* parent = nullptr);
  ~LatentMapPanel() override;

  // A new model clears the map (its latents belong to the old one).
  void setSession(std::shared_ptr<const ModelSession> session);
  void setDataset(const Dataset* dataset);
  // Starts encoding the open dataset (progress and Cancel in the panel); false, after `failed`,
  // without a model or a dataset, or while a job runs.
  bool computeMap();
  void cancel();
  bool busy() const;
  LatentMapJob* job() const { return job_; }

  // Shows a map (the job's result, or one built elsewhere, e.g. by a benchmark).
  void setData(LatentMapData data, const QString& dataset_dir = {});
  const LatentMapData& data() const { return data_; }
  bool hasMap() const { return static_cast<bool>(data_.map); }
  LatentMapView* view() const { return view_; }
  void setColoring(Coloring coloring);

  // The latent on screen (slider, decode, solve): drawn on the map, its neighbours listed.
  void setCurrentLatent(const std::vector<float>& latent);
  const std::optional<Eigen::Vector2d>& currentPoint() const { return current_; }
  const std::vector<LatentNeighbour>& neighbours() const { return neighbours_; }
  QTreeWidget* neighbourList() const { return neighbour_list_; }
  QString hoverText() const { return hover_text_; }

  // The path drawn on the map (map coordinates) and its frames as latents.
  void setPath(const std::vector<Eigen::Vector2d>& path);
  int pathFrames() const;
  void setPathFrames(int frames);
  std::vector<Latent> pathLatents() const;

 signals:
  void latentRequested(const std::vector<float>& latent);
  void gestureStarted();   // a drag over the map begins: its latents form one edit
  void gestureFinished();
  void pathExportRequested(const QString& target);
  void mapReady();
  void failed(const QString& title, const QString& message);

 private:
  void onHovered(int index);
  void showThumbnail(int index, const QImage& image);
  void recolor();
  void updateNeighbours();
  void updatePathControls();
  void finishJob();

  std::shared_ptr<const ModelSession> session_, job_session_;  // job_session_: the model the job encodes with
  QElapsedTimer job_clock_;
  const Dataset* dataset_ = nullptr;
  QString data_dir_;  // the dataset the map was computed from
  LatentMapData data_;
  Coloring coloring_ = Coloring::Identity;
  std::optional<Eigen::Vector2d> current_;
  Latent current_latent_;
  std::vector<LatentNeighbour> neighbours_;
  QString hover_text_;
  QHash<int, QImage> thumbnails_;
  LatentMapView* view_;
  QPushButton *compute_, *cancel_, *path_mode_, *export_path_;
  QSpinBox *max_samples_, *path_frames_;
  QComboBox* coloring_box_;
  QProgressBar* progress_;
  QLabel* summary_;
  QTreeWidget* neighbour_list_;
  LatentMapJob* job_;
  std::unique_ptr<LatestJobRunner> thumbnail_runner_;  // last: stops before the rest goes
};

}  // namespace demea::studio
