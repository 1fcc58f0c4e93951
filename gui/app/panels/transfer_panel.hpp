#pragma once
// TransferPanel: deformation transfer in latent space (paper Sec. 4.3): a source sequence M_i of
// identity A (a clip of the open dataset's test split chosen by identity and sequence labels, or
// several mesh files) and a target M'_0 of identity B in the pose of M_0 give M'_i = M_i + (M'_0 -
// M_0), decoded off the UI thread. A preview shows source and transferred frame side by side and
// plays; the transferred sequence exports as numbered OBJ files.
#include <QWidget>
#include <memory>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/geometry/mesh.hpp"

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QSlider;
class QTimer;

namespace demea::studio {

class MeshView;
class ModelSession;
class SamplePicker;

class TransferPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TransferPanel(QWidget* parent = nullptr);

  void setSession(std::shared_ptr<ModelSession> session);
  void setDataset(const Dataset* dataset);
  // Source clip of the dataset's test split; the target becomes identity `target_identity`'s
  // first frame of the same sequence (or its first sample). False when the labels have no such clip.
  bool chooseClip(const QString& identity, const QString& sequence, const QString& target_identity);
  // Source frames from files (in the given order); false when one cannot be read or does not fit.
  bool chooseSourceFiles(const QStringList& paths);
  void setSourceFrames(std::vector<Vertices> frames, const QString& name);
  SamplePicker* target() const { return target_; }
  int sourceFrameCount() const { return static_cast<int>(source_frames_.size()); }

  // Encodes, transfers and decodes asynchronously; emits `transferred` when done.
  bool transfer();
  bool busy() const { return jobs_ > 0; }
  const std::vector<Vertices>& result() const { return result_; }
  void showFrame(int frame);
  void setPlaying(bool on);
  bool exportSequence(const QString& target);  // a .glb path or a folder
  MeshView* previewView() const { return preview_; }

 signals:
  void transferred();
  void exported(const QStringList& paths);
  void failed(const QString& title, const QString& message);

 private:
  void fillIdentities();
  void fillSequences();
  void finishJob() { --jobs_; }

  std::shared_ptr<ModelSession> session_;
  const Dataset* dataset_ = nullptr;
  QComboBox *identity_, *sequence_, *target_identity_;
  QPushButton *use_clip_, *files_, *run_, *play_, *export_;
  QLabel* source_label_;
  SamplePicker* target_;
  QSlider* frame_slider_;
  QCheckBox* loop_;
  QTimer* timer_;
  MeshView* preview_;
  std::vector<Vertices> source_frames_, result_;
  int jobs_ = 0;
};

}  // namespace demea::studio
