// MainWindow: image-to-mesh reconstruction (issue 14): File ▸ Open image / Open image sequence,
// the Input image dock (panels/image_panel), the background encoding (workers/image_frames) with
// its status-bar progress, the smoothing of a sequence's latents and its export.
#include <QAction>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenuBar>
#include <QProgressBar>
#include <QPushButton>
#include <QSlider>
#include <QStatusBar>

#include "panels/heatmap_panel.hpp"
#include "main_window.hpp"
#include "panels/image_panel.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "demea/render/dataset_images.hpp"
#include "editing/edit_controller.hpp"
#include "model_session.hpp"
#include "workers/image_frames.hpp"
#endif

namespace demea::studio {

void MainWindow::buildImageView() {
  image_panel_ = new ImagePanel(this);
  auto* dock = new QDockWidget(tr("Input image"), this);
  dock->setObjectName("inputImageDock");
  dock->setWidget(image_panel_);
  addDockWidget(Qt::LeftDockWidgetArea, dock);
  if (QDockWidget* facts = findChild<QDockWidget*>("factsDock")) {
    tabifyDockWidget(facts, dock);
    facts->raise();
  }
  QMenu* file = nullptr;
  for (QAction* action : menuBar()->actions())
    if (action->menu() && action->menu()->title() == tr("&File")) file = action->menu();
  QAction* before = nullptr;  // after File ▸ Open dataset folder
  if (file) {
    const QList<QAction*> actions = file->actions();
    for (qsizetype i = 0; i + 1 < actions.size(); ++i)
      if (actions[i]->text() == tr("Open &dataset folder…")) before = actions[i + 1];
  }
  open_image_action_ = new QAction(tr("Open &image…"), this);
  open_image_action_->setObjectName("openImage");
  open_image_sequence_action_ = new QAction(tr("Open image se&quence…"), this);
  open_image_sequence_action_->setObjectName("openImageSequence");
  if (file) {
    file->insertActions(before, {open_image_action_, open_image_sequence_action_});
    file->setToolTipsVisible(true);  // a disabled action says why
  }
  connect(open_image_action_, &QAction::triggered, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Depth or RGB image"), QString(), tr("PNG images (*.png)"));
    if (!path.isEmpty()) openImage(path);
  });
  connect(open_image_sequence_action_, &QAction::triggered, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Folder of PNG frames"));
    if (!dir.isEmpty()) openImageSequence(dir);
  });
  for (QMenu* menu : menuBar()->findChildren<QMenu*>())
    if (menu->title() == tr("&View")) menu->addAction(dock->toggleViewAction());

  image_progress_ = new QProgressBar(this);
  image_progress_->setObjectName("imageProgress");
  image_progress_->setMaximumWidth(200);
  image_progress_->setFormat(tr("encoding %v / %m"));
  image_cancel_ = new QPushButton(tr("Cancel"), this);
  image_cancel_->setObjectName("cancelImageEncoding");
  statusBar()->addPermanentWidget(image_progress_);
  statusBar()->addPermanentWidget(image_cancel_);
  image_progress_->hide();
  image_cancel_->hide();
  connect(image_cancel_, &QPushButton::clicked, this, &MainWindow::cancelImageEncoding);
#if DEMEA_STUDIO_WITH_MODEL
  image_job_ = new ImageEncodeJob(this);
  auto finish = [this] {
    image_progress_->hide();
    image_cancel_->hide();
  };
  connect(image_job_, &ImageEncodeJob::progressed, this, [this](long long done, long long total) {
    image_progress_->setRange(0, static_cast<int>(std::max(1LL, total)));
    image_progress_->setValue(static_cast<int>(done));
  });
  connect(image_job_, &ImageEncodeJob::finished, this, [this, finish](std::shared_ptr<const ImageFrames> frames) {
    finish();
    imagesEncoded(std::move(frames));
  });
  connect(image_job_, &ImageEncodeJob::failed, this, [this, finish](const QString& message) {
    finish();
    showError(tr("Cannot reconstruct %1").arg(QFileInfo(image_source_).fileName()), message);
  });
  connect(image_job_, &ImageEncodeJob::cancelled, this, [this, finish] {
    finish();
    statusBar()->showMessage(tr("Encoding %1 cancelled").arg(image_source_));
  });
  connect(image_panel_, &ImagePanel::frameChanged, this, [this](int frame) { showImageFrame(frame); });
  connect(image_panel_, &ImagePanel::alphaChanged, this, [this](double alpha) {
    if (!image_frames_) return;
    image_latents_ = smooth_latents(image_frames_->latents, alpha);  // cheap: the frames are encoded
    showImageFrame(image_panel_->frame());
  });
  connect(image_panel_, &ImagePanel::exportRequested, this,
          [this](const QString& target) { exportImageSequenceAs(target, ExportChoices{}); });
#endif
  resetImageView();
}

void MainWindow::resetImageView() {
  cancelImageEncoding();
  image_frames_.reset();
  image_latents_.clear();
  image_source_.clear();
  bool image_model = false;
#if DEMEA_STUDIO_WITH_MODEL
  image_model = session_ && session_->imageModel();
#endif
  const QString why = image_model ? QString()
                                  : tr("Needs an image-to-mesh model: open a bundle trained with demea train-image "
                                       "(docs/reconstruction.md)");
  for (QAction* action : {open_image_action_, open_image_sequence_action_}) {
    action->setEnabled(image_model);
    action->setToolTip(image_model ? action->text().remove('&').remove(QChar(0x2026)) : why);
    action->setStatusTip(why);
  }
  image_panel_->clear(image_model ? tr("Open a depth or RGB image (File ▸ Open image…) or a folder of frames (File ▸ "
                                       "Open image sequence…) to see it here beside its reconstruction.")
                                  : why);
}

bool MainWindow::encodingImages() const {
#if DEMEA_STUDIO_WITH_MODEL
  return image_job_ && image_job_->running();
#else
  return false;
#endif
}

void MainWindow::cancelImageEncoding() {
#if DEMEA_STUDIO_WITH_MODEL
  if (image_job_) image_job_->cancel();
#endif
}

bool MainWindow::openImage(const QString& path) { return openImageFrames({path.toStdString()}, path); }

bool MainWindow::openImageSequence(const QString& dir) {
#if DEMEA_STUDIO_WITH_MODEL
  std::vector<std::string> frames;
  try {
    frames = image_sequence_frames(dir.toStdString());
  } catch (const std::exception& e) {
    showError(tr("Cannot open image sequence"), QString::fromStdString(e.what()));
    return false;
  }
  return openImageFrames(frames, dir);
#else
  return openImageFrames({}, dir);
#endif
}

bool MainWindow::openImageFrames(const std::vector<std::string>& frames, const QString& source) {
#if DEMEA_STUDIO_WITH_MODEL
  const QString title = frames.size() == 1 ? tr("Cannot open image") : tr("Cannot open image sequence");
  if (!session_ || !session_->imageModel()) {
    showError(title, tr("%1: the open model has no image encoder; open an image-to-mesh bundle (demea train-image) first")
                         .arg(source));
    return false;
  }
  if (encodingImages()) {
    showError(title, tr("%1: still encoding %2; cancel it first").arg(source, image_source_));
    return false;
  }
  try {
    check_frame(frames.front(), session_->imageModel()->modality());  // at once, before the background work
  } catch (const std::exception& e) {
    showError(title, QString::fromStdString(e.what()));
    return false;
  }
  image_source_ = source;
  image_progress_->setRange(0, static_cast<int>(frames.size()));
  image_progress_->setValue(0);
  image_progress_->show();
  image_cancel_->show();
  statusBar()->showMessage(tr("Encoding %1 (%2 frames)…").arg(source).arg(frames.size()));
  return image_job_->start(session_, frames);
#else
  (void)frames;
  showError(tr("Cannot open image"), tr("%1: this build of Studio cannot open models").arg(source));
  return false;
#endif
}

void MainWindow::imagesEncoded(std::shared_ptr<const ImageFrames> frames) {
#if DEMEA_STUDIO_WITH_MODEL
  // Encoded by a model that is no longer open (the job ended as another document opened): dropped.
  if (!session_ || frames->session != session_ || frames->latents.size() != frames->paths.size()) return;
  image_frames_ = std::move(frames);
  image_latents_ = smooth_latents(image_frames_->latents, image_panel_->alpha());
  image_panel_->setFrameCount(static_cast<int>(image_latents_.size()));
  showImageFrame(0);
  dock("inputImageDock")->raise();
  if (image_frames_->hasTruth(0)) dock("heatmapDock")->raise();
  statusBar()->showMessage(image_frames_->truth_note.isEmpty()
                               ? tr("Reconstructed %1 (%2 frames)").arg(image_source_).arg(image_latents_.size())
                               : tr("Reconstructed %1: %2").arg(image_source_, image_frames_->truth_note));
#else
  (void)frames;
#endif
}

bool MainWindow::showImageFrame(int frame) {
#if DEMEA_STUDIO_WITH_MODEL
  if (!image_frames_ || !session_ || frame < 0 || static_cast<size_t>(frame) >= image_latents_.size()) return false;
  const auto i = static_cast<size_t>(frame);
  const std::string& path = image_frames_->paths[i];
  const render::Modality modality = session_->imageModel()->modality();
  QString caption = tr("<b>%1</b><br>%2 image").arg(QFileInfo(QString::fromStdString(path)).fileName().toHtmlEscaped(),
                                                   QString::fromUtf8(render::modality_name(modality)));
  try {
    const QImage image = frame_preview(path, modality);
    caption += tr(", %1 × %2 pixels (network input %3)").arg(image.width()).arg(image.height()).arg(session_->imageModel()->input_size());
    if (image_latents_.size() > 1) caption += tr("<br>frame %1 of %2, α %3").arg(frame + 1).arg(image_latents_.size()).arg(image_panel_->alpha(), 0, 'f', 2);
    if (const auto truth = image_frames_->truthVertices(i)) {
      heatmap_->setReference(TriMesh{*truth, mesh_.F}, image_frames_->truthName(i));
      caption += tr("<br>ground truth: %1 of %2").arg(image_frames_->truthName(i),
                                                       QString::fromStdString(image_frames_->dataset->dir()).toHtmlEscaped());
    } else {
      heatmap_->clearReference();
      caption += tr("<br>ground truth unknown") + (image_frames_->truth_note.isEmpty() ? QString() : " (" + image_frames_->truth_note.toHtmlEscaped() + ")");
    }
    image_panel_->setImage(image, caption);
  } catch (const std::exception& e) {
    showError(tr("Cannot show %1").arg(QString::fromStdString(path)), QString::fromStdString(e.what()));
    return false;
  }
  if (image_latents_.size() == 1)
    edit_->adoptLatent(image_latents_[i], tr("Reconstruct %1").arg(QFileInfo(QString::fromStdString(path)).fileName()));
  else
    edit_->showTimelinePose(Pose{image_latents_[i], std::nullopt});
  if (image_panel_->frameSlider()->value() != frame) {
    const QSignalBlocker block(image_panel_);
    image_panel_->setFrame(frame);
  }
  return true;
#else
  (void)frame;
  return false;
#endif
}

ExportJob* MainWindow::exportImageSequenceAs(const QString& target, const ExportChoices& choices, bool show_dialog) {
  if (image_latents_.size() < 2) {
    showError(tr("No sequence to export"), tr("%1: open an image sequence first (File ▸ Open image sequence…)").arg(target));
    return nullptr;
  }
  return exportLatentSequence(image_latents_, target, choices, "track", show_dialog);
}

}  // namespace demea::studio
