// MainWindow: building the docks, menus and toolbar (split from main_window.cpp).
#include "main_window.hpp"
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QDir>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPointer>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QStatusBar>
#include <QTextBrowser>
#include <QThread>
#include <QToolBar>
#include <QVBoxLayout>
#include <iostream>
#include "workers/decode_worker.hpp"
#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "panels/heatmap_panel.hpp"
#include "panels/latent_panel.hpp"
#include "views/mesh_view.hpp"
#include "views/comparison_window.hpp"
#include "panels/interpolation_panel.hpp"
#include "model_session.hpp"
#include "panels/transfer_panel.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "dialogs/new_character_model_dialog.hpp"
#include "studio_icons.hpp"
#endif

namespace demea::studio {

void MainWindow::buildDocks() {
  auto add_dock = [this](const QString& name, const QString& title, QWidget* widget, Qt::DockWidgetArea area) {
    auto* dock = new QDockWidget(title, this);
    dock->setObjectName(name);
    dock->setWidget(widget);
    addDockWidget(area, dock);
    return dock;
  };
  facts_ = new QTextBrowser(this);
  facts_->setObjectName("facts");
  facts_->setHtml(tr("<p>No model open.</p>"));
  add_dock("factsDock", tr("Bundle facts"), facts_, Qt::LeftDockWidgetArea);

  latent_ = new LatentPanel(this);
  add_dock("latentDock", tr("Latent space"), latent_, Qt::LeftDockWidgetArea);
  connect(latent_, &LatentPanel::latentChanged, this, &MainWindow::requestDecode);
  connect(latent_, &LatentPanel::encodeFileRequested, this, &MainWindow::encodeMeshFile);
  connect(latent_, &LatentPanel::encodeSampleRequested, this, &MainWindow::encodeTestSample);

  heatmap_ = new HeatmapPanel(view_, this);
  add_dock("heatmapDock", tr("Heatmap"), heatmap_, Qt::RightDockWidgetArea);
  connect(heatmap_, &HeatmapPanel::loadReferenceRequested, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Ground-truth mesh"), QString(), kMeshFilter);
    if (!path.isEmpty()) loadReference(path);
  });
  connect(heatmap_, &HeatmapPanel::statisticsChanged, this, [this](const QString& line) {
    statusBar()->showMessage(line);
  });

  auto* test_set = new QWidget(this);
  auto* layout = new QVBoxLayout(test_set);
  auto* open = new QPushButton(tr("Open dataset folder…"), test_set);
  connect(open, &QPushButton::clicked, this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Dataset folder"));
    if (!dir.isEmpty()) openDataset(dir);
  });
  layout->addWidget(open);
  sample_label_ = new QLabel(tr("No dataset open."), test_set);
  sample_label_->setWordWrap(true);
  layout->addWidget(sample_label_);
  buildDatasetOffer(test_set, layout);
  auto* row = new QHBoxLayout;
  auto* previous = new QPushButton(tr("◀"), test_set);
  sample_index_ = new QSpinBox(test_set);
  sample_index_->setObjectName("testSampleIndex");
  sample_index_->setRange(0, 0);
  sample_index_->setEnabled(false);
  auto* next = new QPushButton(tr("▶"), test_set);
  row->addWidget(previous);
  row->addWidget(sample_index_, 1);
  row->addWidget(next);
  layout->addLayout(row);
  reconstruct_ = new QCheckBox(tr("Show the model's reconstruction"), test_set);
  reconstruct_->setChecked(true);
  layout->addWidget(reconstruct_);
  layout->addStretch();
  connect(previous, &QPushButton::clicked, sample_index_, &QSpinBox::stepDown);
  connect(next, &QPushButton::clicked, sample_index_, &QSpinBox::stepUp);
  connect(sample_index_, &QSpinBox::valueChanged, this, [this](int i) { showTestSample(i); });
  connect(reconstruct_, &QCheckBox::toggled, this, [this] { showTestSample(sample_index_->value()); });
  auto* dock = add_dock("testSetDock", tr("Test set"), test_set, Qt::RightDockWidgetArea);
  tabifyDockWidget(dock, findChild<QDockWidget*>("heatmapDock"));
  findChild<QDockWidget*>("heatmapDock")->raise();
  buildModelDocks();
}

void MainWindow::buildModelDocks() {
#if DEMEA_STUDIO_WITH_MODEL
  auto add_bottom_dock = [this](const QString& name, const QString& title, QWidget* widget) {
    auto* dock = new QDockWidget(title, this);
    dock->setObjectName(name);
    dock->setWidget(widget);
    addDockWidget(Qt::BottomDockWidgetArea, dock);
    return dock;
  };
  interpolation_ = new InterpolationPanel(this);
  transfer_ = new TransferPanel(this);
  auto* interpolation_dock = add_bottom_dock("interpolationDock", tr("Interpolation"), interpolation_);
  auto* transfer_dock = add_bottom_dock("transferDock", tr("Deformation transfer"), transfer_);
  tabifyDockWidget(interpolation_dock, transfer_dock);
  interpolation_dock->raise();
  connect(interpolation_, &InterpolationPanel::latentRequested, latent_, &LatentPanel::setLatent);
  auto report_export = [this](const QStringList& paths) {
    if (paths.size() == 1) statusBar()->showMessage(tr("Wrote %1").arg(paths.value(0)));
    else statusBar()->showMessage(tr("Wrote %1 frames: %2 … %3").arg(paths.size()).arg(paths.value(0), paths.value(paths.size() - 1)));
  };
  auto show_error = [this](const QString& title, const QString& message) { showError(title, message); };
  connect(interpolation_, &InterpolationPanel::failed, this, show_error);
  connect(transfer_, &TransferPanel::failed, this, show_error);
  connect(interpolation_, &InterpolationPanel::exported, this, report_export);
  connect(transfer_, &TransferPanel::exported, this, report_export);
#endif
}

ComparisonWindow* MainWindow::comparisonWindow() {
#if DEMEA_STUDIO_WITH_MODEL
  if (!comparison_) {
    comparison_ = new ComparisonWindow(this);
    connect(comparison_, &ComparisonWindow::failed, this,
            [this](const QString& title, const QString& message) { showError(title, message); });
    if (dataset_) comparison_->setDataset(&*dataset_);
  }
#endif
  return comparison_;
}

bool MainWindow::addBundleToComparison(const QString& path) {
#if DEMEA_STUDIO_WITH_MODEL
  ComparisonWindow* window = comparisonWindow();
  window->show();
  window->raise();
  return window->addBundle(path);
#else
  showError(tr("Cannot compare"), tr("%1: this build of DEMEA Studio was made without the engine's model library").arg(path));
  return false;
#endif
}

NewCharacterModelDialog* MainWindow::newCharacterModelDialog() {
#if DEMEA_STUDIO_WITH_MODEL
  if (!new_character_) {
    new_character_ = new NewCharacterModelDialog(this);
    connect(new_character_, &NewCharacterModelDialog::failed, this, &MainWindow::showError);
    connect(new_character_, &NewCharacterModelDialog::modelBuilt, this, [this](const QString& bundle, const QString& summary) {
      if (openBundle(bundle)) statusBar()->showMessage(tr("New model %1: %2").arg(QFileInfo(bundle).fileName(), summary));
    });
  }
  return new_character_;
#else
  showError(tr("Cannot build a model"), tr("this build of DEMEA Studio was made without the engine's model library"));
  return nullptr;
#endif
}

void MainWindow::buildActions() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QToolBar* toolbar = addToolBar(tr("Main"));
  toolbar->setObjectName("mainToolbar");
  auto* open = file->addAction(studio_icon(StudioIcon::Open), tr("&Open…"), this, [this] {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Open model or mesh"), QString(),
        tr("Models and meshes (*.demea *.obj *.ply *.off *.stl *.glb *.gltf *.fbx *.dae);;All files (*)"));
    if (!path.isEmpty()) openFile(path);
  });
  open->setShortcut(QKeySequence::Open);
  toolbar->addAction(open);
  file->addAction(tr("&New model from character…"), this, [this] {
    if (NewCharacterModelDialog* dialog = newCharacterModelDialog()) {
      dialog->show();
      dialog->raise();
      dialog->activateWindow();
    }
  })->setObjectName("newModelFromCharacter");
  file->addAction(tr("Open &dataset folder…"), this, [this] {
    const QString dir = QFileDialog::getExistingDirectory(this, tr("Dataset folder"));
    if (!dir.isEmpty()) openDataset(dir);
  });
  file->addAction(tr("Add &bundle to comparison…"), this, [this] {
    const QStringList paths = QFileDialog::getOpenFileNames(this, tr("Bundles to compare"), QString(),
                                                            tr("Model bundles (*.demea)"));
    for (const QString& path : paths) addBundleToComparison(path);
  });
  file->addAction(studio_icon(StudioIcon::Heatmap), tr("Load &ground truth…"), this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Ground-truth mesh"), QString(), kMeshFilter);
    if (!path.isEmpty()) loadReference(path);
  })->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_G));
  recent_menu_ = file->addMenu(tr("Open &recent"));
  updateRecentMenu();
  QMenu* demos = file->addMenu(tr("Demo &models"));
  demos->setObjectName("demoModelsMenu");
  for (const QString& path : demoModelPaths()) {
    const QString name = QFileInfo(path).completeBaseName();
    const QString label = name.startsWith("body-demea") ? tr("%1: a character to pose (drag its ED nodes)").arg(name)
                          : name == "hand-demea-8"      ? tr("%1: the smallest demo").arg(name)
                          : name == "face-demea-8"      ? tr("%1: a face with expressions").arg(name)
                                                        : name;
    demos->addAction(label, this, [this, path] { openFile(path); })->setToolTip(path);
  }
  demos->setEnabled(!demos->isEmpty());
  file->addSeparator();
  auto* export_action = file->addAction(studio_icon(StudioIcon::Export), tr("&Export mesh…"), this,
                                        &MainWindow::exportMeshDialog);
  export_action->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
  file->addAction(studio_icon(StudioIcon::Export), tr("Export &animation…"), this, &MainWindow::exportAnimationDialog)
      ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E));
  auto* shot = file->addAction(studio_icon(StudioIcon::Screenshot), tr("Save &screenshot…"), this,
                               &MainWindow::saveScreenshotDialog);
  shot->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
  toolbar->addAction(shot);
  file->addSeparator();
  file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  toolbar->addSeparator();
  wireframe_action_ = view->addAction(studio_icon(StudioIcon::Wireframe), tr("&Wireframe"));
  wireframe_action_->setCheckable(true);
  wireframe_action_->setShortcut(QKeySequence(Qt::Key_W));
  connect(wireframe_action_, &QAction::toggled, view_, &MeshView::setWireframe);
  graph_action_ = view->addAction(studio_icon(StudioIcon::Graph), tr("ED &graph"));
  graph_action_->setCheckable(true);
  graph_action_->setShortcut(QKeySequence(Qt::Key_G));
  connect(graph_action_, &QAction::toggled, view_, &MeshView::setGraphVisible);
  ghost_action_ = view->addAction(studio_icon(StudioIcon::Ghost), tr("Template g&host"));
  ghost_action_->setCheckable(true);
  ghost_action_->setShortcut(QKeySequence(Qt::Key_T));
  connect(ghost_action_, &QAction::toggled, view_, &MeshView::setGhostVisible);
  handles_action_ = view->addAction(tr("Drag ED &nodes"));
  handles_action_->setCheckable(true);
  handles_action_->setShortcut(QKeySequence(Qt::Key_H));
  connect(handles_action_, &QAction::toggled, this, [this](bool on) {
    view_->setHandleMode(on);
    if (on) graph_action_->setChecked(true);
  });
  toolbar->addActions({wireframe_action_, graph_action_, ghost_action_});
  view->addSeparator();
  const std::pair<QString, CameraPreset> presets[] = {{tr("&Front"), CameraPreset::Front},
                                                      {tr("&Side"), CameraPreset::Side},
                                                      {tr("&Top"), CameraPreset::Top},
                                                      {tr("&Isometric"), CameraPreset::Iso}};
  int key = Qt::Key_1;
  for (const auto& [name, preset] : presets) {
    auto* action = view->addAction(studio_icon(StudioIcon::Camera), tr("Camera: %1").arg(name), this,
                                   [this, p = preset] { view_->setCameraPreset(p); });
    action->setShortcut(QKeySequence(key++));
  }
  view->addSeparator();
  for (QDockWidget* dock : findChildren<QDockWidget*>()) view->addAction(dock->toggleViewAction());

  QMenu* latent = menuBar()->addMenu(tr("&Latent"));
  latent->addAction(studio_icon(StudioIcon::Reset), tr("&Reset all"), latent_, &LatentPanel::resetAll)
      ->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_R));
  auto* random = latent->addAction(studio_icon(StudioIcon::Random), tr("Random &sample"), latent_,
                                   &LatentPanel::randomSample);
  random->setShortcut(QKeySequence(Qt::Key_Space));
  toolbar->addSeparator();
  toolbar->addAction(random);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&About DEMEA Studio"), this, [this] {
    QMessageBox::about(this, tr("About DEMEA Studio"),
                       tr("<b>DEMEA Studio %1</b><p>Explore deep mesh autoencoders with an embedded "
                          "deformation layer (Tretschk et al., ECCV 2020).</p>")
                           .arg(DEMEA_VERSION));
  });
}


}  // namespace demea::studio
