#include "panels/interpolation_panel.hpp"

#include <QCheckBox>
#include <QFileDialog>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSpinBox>
#include <QTimer>
#include <QVBoxLayout>
#include <cmath>

#include "workers/async_task.hpp"
#include "demea/io/sequence_io.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/sample_picker.hpp"
#include "sequence_export.hpp"

namespace demea::studio {

namespace {
constexpr int kAlphaSteps = 100;
constexpr int kPlaybackIntervalMs = 40;

struct EncodedStrip {
  Latent source, target;
  TriMesh strip;
};
}  // namespace

InterpolationPanel::InterpolationPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QHBoxLayout(this);
  auto* controls = new QVBoxLayout;
  source_ = new SamplePicker(tr("Source"), this);
  source_->setObjectName("interpolationSource");
  target_ = new SamplePicker(tr("Target"), this);
  target_->setObjectName("interpolationTarget");
  controls->addWidget(source_);
  controls->addWidget(target_);

  auto* alpha_row = new QHBoxLayout;
  alpha_row->addWidget(new QLabel(tr("α"), this));
  alpha_slider_ = new QSlider(Qt::Horizontal, this);
  alpha_slider_->setObjectName("alphaSlider");
  alpha_slider_->setRange(0, kAlphaSteps);
  alpha_row->addWidget(alpha_slider_, 1);
  alpha_label_ = new QLabel("0.00", this);
  alpha_label_->setMinimumWidth(36);
  alpha_row->addWidget(alpha_label_);
  controls->addLayout(alpha_row);

  auto* play_row = new QHBoxLayout;
  play_ = new QPushButton(tr("▶ Play"), this);
  play_->setObjectName("playInterpolation");
  play_->setCheckable(true);
  loop_ = new QCheckBox(tr("Loop"), this);
  loop_->setChecked(true);
  frames_ = new QSpinBox(this);
  frames_->setObjectName("interpolationFrames");
  frames_->setRange(2, 1000);
  frames_->setValue(30);
  frames_->setSuffix(tr(" frames"));
  export_ = new QPushButton(tr("Export sequence"), this);
  play_row->addWidget(play_);
  play_row->addWidget(loop_);
  play_row->addWidget(frames_);
  play_row->addWidget(export_);
  controls->addLayout(play_row);
  controls->addStretch();
  layout->addLayout(controls);

  strip_ = new MeshView(this);
  strip_->setObjectName("interpolationStrip");
  strip_->setMinimumSize(360, 160);
  strip_->setCaption(tr("Choose a source and a target to see alpha = 0, 0.2, ..., 1"));
  layout->addWidget(strip_, 2);

  timer_ = new QTimer(this);
  timer_->setInterval(kPlaybackIntervalMs);
  connect(timer_, &QTimer::timeout, this, &InterpolationPanel::advanceFrame);
  connect(play_, &QPushButton::toggled, this, &InterpolationPanel::setPlaying);
  connect(alpha_slider_, &QSlider::valueChanged, this, &InterpolationPanel::showAlpha);
  for (SamplePicker* picker : {source_, target_}) {
    connect(picker, &SamplePicker::changed, this, &InterpolationPanel::update);
    connect(picker, &SamplePicker::refused, this, [this](const QString& m) { emit failed(tr("Cannot use mesh"), m); });
  }
  attach_sequence_export_menu(export_, "interpolation", [this](const QString& target) { exportSequence(target); });
  setEnabled(false);
}

void InterpolationPanel::setSession(std::shared_ptr<ModelSession> session) {
  session_ = std::move(session);
  ++generation_;
  source_latent_.clear();
  target_latent_.clear();
  setPlaying(false);
  setEnabled(static_cast<bool>(session_));
  const int vertices = session_ ? session_->meshTemplate().mesh.num_vertices() : 0;
  source_->setVertexCount(vertices);
  target_->setVertexCount(vertices);
  strip_->clearMesh();
  update();
}

void InterpolationPanel::setDataset(const Dataset* dataset) {
  source_->setDataset(dataset);
  target_->setDataset(dataset);
  if (!dataset || dataset->test().samples() < 2) return;
  // A target of another identity than the source, when the labels tell.
  const auto& labels = dataset->meta().test_labels;
  int target = 1;
  for (size_t i = 1; i < labels.size(); ++i)
    if (labels[i].identity != labels[0].identity && labels[i].sequence != labels[0].sequence) {
      target = static_cast<int>(i);
      break;
    }
  source_->chooseSample(0);
  target_->chooseSample(target);
}

bool InterpolationPanel::update() {
  if (!session_ || !source_->mesh() || !target_->mesh()) return false;
  const long long generation = ++generation_;
  ++jobs_;
  auto session = session_;
  const Vertices source = *source_->mesh(), target = *target_->mesh();
  run_in_background<EncodedStrip>(
      this,
      [session, source, target] {
        EncodedStrip out{session->encode(source), session->encode(target), {}};
        const auto frames = session->decodeBatch(interpolate_latents(out.source, out.target, kStripMeshes));
        out.strip = lay_out_in_row(frames, session->meshTemplate().mesh.F);
        return out;
      },
      [this, generation](EncodedStrip result) {
        finishJob();
        if (generation != generation_) return;
        source_latent_ = std::move(result.source);
        target_latent_ = std::move(result.target);
        // VTK's caption font has no Greek letters or arrows.
        strip_->setCaption(tr("alpha = 0, 0.2, 0.4, 0.6, 0.8, 1   (%1 -> %2)").arg(source_->name(), target_->name()));
        strip_->setMesh(result.strip);
        strip_->frameTightly();
        showAlpha();
        emit stripReady();
      },
      [this](const QString& message) {
        finishJob();
        emit failed(tr("Interpolation failed"), message);
      });
  return true;
}

void InterpolationPanel::finishJob() { --jobs_; }

double InterpolationPanel::alpha() const { return static_cast<double>(alpha_slider_->value()) / kAlphaSteps; }

void InterpolationPanel::setAlpha(double alpha) {
  alpha_slider_->setValue(static_cast<int>(std::lround(std::clamp(alpha, 0.0, 1.0) * kAlphaSteps)));
}

int InterpolationPanel::frameCount() const { return frames_->value(); }
void InterpolationPanel::setFrameCount(int frames) { frames_->setValue(frames); }
bool InterpolationPanel::playing() const { return timer_->isActive(); }
void InterpolationPanel::setLooping(bool on) { loop_->setChecked(on); }

void InterpolationPanel::setPlaying(bool on) {
  if (on && !ready()) on = false;
  {
    const QSignalBlocker block(play_);
    play_->setChecked(on);
    play_->setText(on ? tr("⏸ Pause") : tr("▶ Play"));
  }
  if (on) {
    frame_ = static_cast<int>(std::lround(alpha() * (frameCount() - 1)));
    if (frame_ >= frameCount() - 1) frame_ = 0;
    timer_->start();
  } else {
    timer_->stop();
  }
}

void InterpolationPanel::advanceFrame() {
  ++frame_;
  if (frame_ >= frameCount()) {
    if (!loop_->isChecked()) return setPlaying(false);
    frame_ = 0;
  }
  setAlpha(interpolation_alphas(frameCount())[static_cast<size_t>(frame_)]);
}

Latent InterpolationPanel::latentAt(double alpha) const {
  if (!ready()) return {};
  return lerp_latent(source_latent_, target_latent_, alpha);
}

void InterpolationPanel::showAlpha() {
  alpha_label_->setText(QString::number(alpha(), 'f', 2));
  if (ready()) emit latentRequested(latentAt(alpha()));
}

std::vector<Latent> InterpolationPanel::sequenceLatents() const {
  if (!ready()) return {};
  return interpolate_latents(source_latent_, target_latent_, frameCount());
}

bool InterpolationPanel::exportSequence(const QString& target) {
  if (!ready()) return false;
  ++jobs_;
  auto session = session_;
  const auto latents = sequenceLatents();
  const std::string path = target.toStdString();
  run_in_background<std::vector<std::string>>(
      this,
      [session, latents, path] {
        return save_sequence(path, "interpolation", session->decodeBatch(latents), session->meshTemplate().mesh.F,
                             session->info().units, 1000.0 / kPlaybackIntervalMs);
      },
      [this](std::vector<std::string> paths) {
        finishJob();
        QStringList list;
        for (const auto& p : paths) list << QString::fromStdString(p);
        emit exported(list);
      },
      [this](const QString& message) {
        finishJob();
        emit failed(tr("Cannot export the sequence"), message);
      });
  return true;
}

}  // namespace demea::studio
