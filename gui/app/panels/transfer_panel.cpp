#include "panels/transfer_panel.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QTimer>
#include <QVBoxLayout>

#include "workers/async_task.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/io/sequence_io.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/sample_picker.hpp"
#include "sequence_export.hpp"

namespace demea::studio {

namespace {
constexpr int kPlaybackIntervalMs = 80;

QStringList to_qt(const std::vector<std::string>& names) {
  QStringList list;
  for (const auto& n : names) list << QString::fromStdString(n);
  return list;
}
}  // namespace

TransferPanel::TransferPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QHBoxLayout(this);
  auto* controls = new QVBoxLayout;
  auto* form = new QFormLayout;
  identity_ = new QComboBox(this);
  identity_->setObjectName("sourceIdentity");
  sequence_ = new QComboBox(this);
  sequence_->setObjectName("sourceSequence");
  target_identity_ = new QComboBox(this);
  target_identity_->setObjectName("targetIdentity");
  form->addRow(tr("Source identity (A)"), identity_);
  form->addRow(tr("Sequence"), sequence_);
  form->addRow(tr("Target identity (B)"), target_identity_);
  controls->addLayout(form);
  auto* source_row = new QHBoxLayout;
  use_clip_ = new QPushButton(tr("Use clip"), this);
  use_clip_->setEnabled(false);  // until a dataset with labels is open
  files_ = new QPushButton(tr("Source mesh files…"), this);
  source_row->addWidget(use_clip_);
  source_row->addWidget(files_);
  controls->addLayout(source_row);
  source_label_ = new QLabel(tr("No source sequence."), this);
  source_label_->setWordWrap(true);
  controls->addWidget(source_label_);
  target_ = new SamplePicker(tr("Target M'₀"), this);
  target_->setObjectName("transferTarget");
  controls->addWidget(target_);
  auto* run_row = new QHBoxLayout;
  run_ = new QPushButton(tr("Transfer"), this);
  run_->setObjectName("runTransfer");
  play_ = new QPushButton(tr("▶ Play"), this);
  play_->setCheckable(true);
  loop_ = new QCheckBox(tr("Loop"), this);
  loop_->setChecked(true);
  export_ = new QPushButton(tr("Export sequence"), this);
  run_row->addWidget(run_);
  run_row->addWidget(play_);
  run_row->addWidget(loop_);
  run_row->addWidget(export_);
  controls->addLayout(run_row);
  frame_slider_ = new QSlider(Qt::Horizontal, this);
  frame_slider_->setObjectName("transferFrame");
  frame_slider_->setRange(0, 0);
  controls->addWidget(frame_slider_);
  controls->addStretch();
  layout->addLayout(controls);

  preview_ = new MeshView(this);
  preview_->setObjectName("transferPreview");
  preview_->setMinimumSize(320, 160);
  preview_->setCaption(tr("Source M_i (left) and transferred M'_i (right)"));
  layout->addWidget(preview_, 2);

  timer_ = new QTimer(this);
  timer_->setInterval(kPlaybackIntervalMs);
  connect(timer_, &QTimer::timeout, this, [this] {
    int next = frame_slider_->value() + 1;
    if (next > frame_slider_->maximum()) {
      if (!loop_->isChecked()) return setPlaying(false);
      next = 0;
    }
    frame_slider_->setValue(next);
  });
  connect(identity_, &QComboBox::currentIndexChanged, this, &TransferPanel::fillSequences);
  connect(use_clip_, &QPushButton::clicked, this, [this] {
    chooseClip(identity_->currentText(), sequence_->currentText(), target_identity_->currentText());
  });
  connect(files_, &QPushButton::clicked, this, [this] {
    QStringList paths = QFileDialog::getOpenFileNames(this, tr("Source sequence (frames in name order)"), QString(),
                                                      tr("Meshes (*.obj *.ply *.off *.stl);;All files (*)"));
    paths.sort();
    if (!paths.isEmpty()) chooseSourceFiles(paths);
  });
  connect(target_, &SamplePicker::refused, this, [this](const QString& m) { emit failed(tr("Cannot use mesh"), m); });
  connect(run_, &QPushButton::clicked, this, &TransferPanel::transfer);
  connect(play_, &QPushButton::toggled, this, &TransferPanel::setPlaying);
  connect(frame_slider_, &QSlider::valueChanged, this, &TransferPanel::showFrame);
  attach_sequence_export_menu(export_, "transfer", [this](const QString& target) { exportSequence(target); });
  setEnabled(false);
}

void TransferPanel::setSession(std::shared_ptr<ModelSession> session) {
  session_ = std::move(session);
  setPlaying(false);
  setEnabled(static_cast<bool>(session_));
  const int vertices = session_ ? session_->meshTemplate().mesh.num_vertices() : 0;
  target_->setVertexCount(vertices);
  if (!source_frames_.empty() && source_frames_.front().rows() != vertices) {
    source_frames_.clear();
    source_label_->setText(tr("No source sequence."));
  }
  result_.clear();
  preview_->clearMesh();
}

void TransferPanel::setDataset(const Dataset* dataset) {
  dataset_ = dataset;
  target_->setDataset(dataset);
  fillIdentities();
}

void TransferPanel::fillIdentities() {
  const QStringList identities = dataset_ ? to_qt(label_identities(dataset_->meta().test_labels)) : QStringList();
  {
    const QSignalBlocker block(identity_);
    identity_->clear();
    identity_->addItems(identities);
  }
  target_identity_->clear();
  target_identity_->addItems(identities);
  if (identities.size() > 1) target_identity_->setCurrentIndex(1);
  use_clip_->setEnabled(!identities.isEmpty());
  fillSequences();
}

void TransferPanel::fillSequences() {
  sequence_->clear();
  if (dataset_)
    sequence_->addItems(to_qt(label_sequences(dataset_->meta().test_labels, identity_->currentText().toStdString())));
}

bool TransferPanel::chooseClip(const QString& identity, const QString& sequence, const QString& target_identity) {
  if (!dataset_) return false;
  const auto& labels = dataset_->meta().test_labels;
  const auto clip = clip_indices(labels, identity.toStdString(), sequence.toStdString());
  if (clip.empty()) {
    emit failed(tr("No such clip"), tr("the test split has no frames of %1 / %2").arg(identity, sequence));
    return false;
  }
  std::vector<Vertices> frames;
  for (int64_t i : clip) frames.push_back(dataset_->test().sample_vertices(i));
  setSourceFrames(std::move(frames), tr("%1 / %2 (test samples %3 …)").arg(identity, sequence).arg(clip.front()));
  // Target: B's first frame of the same sequence, else B's first sample.
  auto target = clip_indices(labels, target_identity.toStdString(), sequence.toStdString());
  if (target.empty())
    for (const std::string& s : label_sequences(labels, target_identity.toStdString()))
      if (target.empty()) target = clip_indices(labels, target_identity.toStdString(), s);
  if (!target.empty()) target_->chooseSample(static_cast<int>(target.front()));
  return true;
}

bool TransferPanel::chooseSourceFiles(const QStringList& paths) {
  std::vector<Vertices> frames;
  try {
    for (const QString& path : paths) frames.push_back(load_mesh(path.toStdString(), template_vertex_order()).V);
  } catch (const std::exception& e) {
    emit failed(tr("Cannot read the source sequence"), QString::fromStdString(e.what()));
    return false;
  }
  const int vertices = session_ ? session_->meshTemplate().mesh.num_vertices() : 0;
  for (int i = 0; i < paths.size(); ++i)
    if (frames[static_cast<size_t>(i)].rows() != vertices) {
      emit failed(tr("Cannot read the source sequence"),
                  tr("%1 has %2 vertices, the model's template has %3").arg(paths[i]).arg(frames[static_cast<size_t>(i)].rows()).arg(vertices));
      return false;
    }
  setSourceFrames(std::move(frames), tr("%1 files (%2 …)").arg(paths.size()).arg(QFileInfo(paths.front()).fileName()));
  return true;
}

void TransferPanel::setSourceFrames(std::vector<Vertices> frames, const QString& name) {
  source_frames_ = std::move(frames);
  result_.clear();
  source_label_->setText(tr("Source: %1, %2 frames").arg(name).arg(source_frames_.size()));
}

bool TransferPanel::transfer() {
  if (!session_ || source_frames_.empty() || !target_->mesh()) {
    emit failed(tr("Cannot transfer"), tr("choose a source sequence and a target mesh first"));
    return false;
  }
  ++jobs_;
  setPlaying(false);
  auto session = session_;
  const auto source = source_frames_;
  const Vertices target = *target_->mesh();
  run_in_background<std::vector<Vertices>>(
      this,
      [session, source, target] {
        std::vector<Latent> latents;
        for (const Vertices& frame : source) latents.push_back(session->encode(frame));
        return session->decodeBatch(transfer_latents(latents, session->encode(target)));
      },
      [this](std::vector<Vertices> frames) {
        finishJob();
        result_ = std::move(frames);
        frame_slider_->setRange(0, static_cast<int>(result_.size()) - 1);
        frame_slider_->setValue(0);
        showFrame(0);
        preview_->frameTightly();
        emit transferred();
      },
      [this](const QString& message) {
        finishJob();
        emit failed(tr("Deformation transfer failed"), message);
      });
  return true;
}

void TransferPanel::showFrame(int frame) {
  if (!session_ || frame < 0 || frame >= static_cast<int>(result_.size())) return;
  const TriMesh pair = lay_out_in_row({source_frames_[static_cast<size_t>(frame)], result_[static_cast<size_t>(frame)]},
                                      session_->meshTemplate().mesh.F);
  if (preview_->vertexCount() == pair.num_vertices()) preview_->setPositions(pair.V);
  else preview_->setMesh(pair);
  preview_->setCaption(tr("frame %1 / %2: source M_%1 (left), transferred M'_%1 (right)")
                           .arg(frame).arg(result_.size() - 1));
}

void TransferPanel::setPlaying(bool on) {
  if (on && result_.size() < 2) on = false;
  {
    const QSignalBlocker block(play_);
    play_->setChecked(on);
    play_->setText(on ? tr("⏸ Pause") : tr("▶ Play"));
  }
  if (on) timer_->start();
  else timer_->stop();
}

bool TransferPanel::exportSequence(const QString& target) {
  if (!session_ || result_.empty()) return false;
  try {
    QStringList list;
    for (const auto& p : save_sequence(target.toStdString(), "transfer", result_, session_->meshTemplate().mesh.F,
                                       session_->info().units, 1000.0 / kPlaybackIntervalMs))
      list << QString::fromStdString(p);
    emit exported(list);
  } catch (const std::exception& e) {
    emit failed(tr("Cannot export the sequence"), QString::fromStdString(e.what()));
    return false;
  }
  return true;
}

}  // namespace demea::studio
