#pragma once
// InterpolationPanel: latent interpolation between a source and a target mesh (paper Sec. 4.3,
// Fig. "Interpolation results"). Both are encoded, I(alpha) = (1 - alpha) S + alpha T is sent to
// the main view through `latentRequested`, a strip shows the decoded meshes at alpha 0, 0.2, ..., 1
// side by side, and the sequence plays, loops and exports as numbered OBJ files. All encoding and
// batch decoding runs off the UI thread.
#include <QWidget>
#include <memory>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/geometry/mesh.hpp"

class QCheckBox;
class QLabel;
class QPushButton;
class QSlider;
class QSpinBox;
class QTimer;

namespace demea::studio {

class MeshView;
class ModelSession;
class SamplePicker;

class InterpolationPanel : public QWidget {
  Q_OBJECT
 public:
  static constexpr int kStripMeshes = 6;  // alpha 0, 0.2, ..., 1 as in the paper's figure

  explicit InterpolationPanel(QWidget* parent = nullptr);

  void setSession(std::shared_ptr<ModelSession> session);
  void setDataset(const Dataset* dataset);
  SamplePicker* source() const { return source_; }
  SamplePicker* target() const { return target_; }
  MeshView* stripView() const { return strip_; }

  // Encodes both endpoints and rebuilds the strip (asynchronously); false without a model or
  // without both endpoints.
  bool update();
  bool ready() const { return !source_latent_.empty() && !target_latent_.empty(); }
  bool busy() const { return jobs_ > 0; }
  double alpha() const;
  void setAlpha(double alpha);
  int frameCount() const;
  void setFrameCount(int frames);
  void setPlaying(bool on);
  bool playing() const;
  void setLooping(bool on);
  // The latent at `alpha` (empty until ready()).
  Latent latentAt(double alpha) const;
  // The frameCount() latents from source to target (empty until ready()).
  std::vector<Latent> sequenceLatents() const;
  // Decodes frameCount() frames and writes dir/interpolation_0000.obj, ...; emits `exported`.
  bool exportSequence(const QString& target);  // a .glb path or a folder

 signals:
  void latentRequested(const std::vector<float>& z);
  void stripReady();
  void exported(const QStringList& paths);
  void failed(const QString& title, const QString& message);

 private:
  void showAlpha();
  void advanceFrame();
  void finishJob();

  std::shared_ptr<ModelSession> session_;
  SamplePicker *source_, *target_;
  QSlider* alpha_slider_;
  QLabel* alpha_label_;
  QSpinBox* frames_;
  QPushButton *play_, *export_;
  QCheckBox* loop_;
  QTimer* timer_;
  MeshView* strip_;
  Latent source_latent_, target_latent_;
  int frame_ = 0, jobs_ = 0;
  long long generation_ = 0;  // results of an older endpoint pair are dropped
};

}  // namespace demea::studio
