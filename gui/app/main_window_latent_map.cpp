// MainWindow: the Latent map dock (panels/latent_map_panel) and what it is wired to: the latent
// sliders, the decoded and solved poses it draws, and the sequence export of its drawn path.
#include <QDockWidget>
#include <QMenuBar>

#include "panels/latent_panel.hpp"
#include "main_window.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "editing/edit_controller.hpp"
#include "panels/latent_map_panel.hpp"
#endif

namespace demea::studio {

void MainWindow::buildLatentMap() {
#if DEMEA_STUDIO_WITH_MODEL
  latent_map_ = new LatentMapPanel(this);
  auto* dock = new QDockWidget(tr("Latent map"), this);
  dock->setObjectName("latentMapDock");
  dock->setWidget(latent_map_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  if (QDockWidget* editing = findChild<QDockWidget*>("editingDock")) {
    tabifyDockWidget(editing, dock);
    editing->raise();  // the map is one click away; the editing panel stays in front
  }
  // A click or a drag on the map moves the sliders like a user would: one undo step per gesture.
  connect(latent_map_, &LatentMapPanel::latentRequested, latent_, &LatentPanel::setLatent);
  connect(latent_map_, &LatentMapPanel::gestureStarted, latent_, &LatentPanel::sliderGestureStarted);
  connect(latent_map_, &LatentMapPanel::gestureFinished, latent_, &LatentPanel::sliderGestureFinished);
  // The marker follows the sliders at once, and every pose the view shows (decodes, solves, undo).
  connect(latent_, &LatentPanel::latentChanged, latent_map_, &LatentMapPanel::setCurrentLatent);
  connect(edit_, &EditController::meshShown, latent_map_, [this] { latent_map_->setCurrentLatent(edit_->shownPose().latent); });
  connect(latent_map_, &LatentMapPanel::failed, this, &MainWindow::showError);
  connect(latent_map_, &LatentMapPanel::pathExportRequested, this,
          [this](const QString& target) { exportLatentPathAs(target, ExportChoices{}); });
  for (QMenu* menu : menuBar()->findChildren<QMenu*>())
    if (menu->title() == tr("&Latent")) menu->addAction(dock->toggleViewAction());
#endif
}

}  // namespace demea::studio
