// File ▸ Export mesh and File ▸ Export animation: an ExportDialog, then an ExportJob.
#include <QFileInfo>
#include <QMessageBox>
#include <QStatusBar>

#include "demea/io/export.hpp"
#include "dialogs/export_dialog.hpp"
#include "workers/export_job.hpp"
#include "main_window.hpp"
#include "views/mesh_view.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "demea/core/latent_ops.hpp"
#include "panels/interpolation_panel.hpp"
#include "panels/latent_map_panel.hpp"
#include "model_session.hpp"
#endif

namespace demea::studio {
#if DEMEA_STUDIO_WITH_MODEL
namespace {

// Decodes `latents` in chunks, reporting step 0, so the progress bar moves and Cancel is heard.
template <class Session>
std::vector<Vertices> decode_with_progress(const Session& session, const std::vector<Latent>& latents,
                                           const Progress& progress) {
  constexpr size_t kChunk = 8;
  std::vector<Vertices> frames;
  const auto total = static_cast<long long>(latents.size());
  for (size_t start = 0; start < latents.size(); start += kChunk) {
    const std::vector<Latent> chunk(latents.begin() + static_cast<std::ptrdiff_t>(start),
                                    latents.begin() + static_cast<std::ptrdiff_t>(std::min(start + kChunk, latents.size())));
    for (auto& V : session.decodeBatch(chunk)) frames.push_back(std::move(V));
    if (!progress.update(static_cast<long long>(frames.size()), total, "decoding frames")) throw Cancelled();
  }
  return frames;
}

}  // namespace
#endif

std::string MainWindow::exportUnits() const {
#if DEMEA_STUDIO_WITH_MODEL
  if (session_) return session_->info().units;
#endif
  return dataset_ ? dataset_->meta().units : "m";
}

ExportJob* MainWindow::exportMeshAs(const QString& path, const ExportChoices& choices, bool show_dialog) {
  if (!view_->hasMesh()) {
    showError(tr("Nothing to export"), tr("open a model or a mesh first"));
    return nullptr;
  }
  const TriMesh mesh{view_->positions(), mesh_.F};
  Eigen::VectorXi representative;
  UpDirection data_up;
#if DEMEA_STUDIO_WITH_MODEL
  if (session_ && session_->meshTemplate().representative.size() == mesh.V.rows())
    representative = session_->meshTemplate().representative;
  if (session_) data_up = session_->info().up;
#endif
  const ExportOptions options = to_export_options(choices, exportUnits(), representative,
                                                  QFileInfo(path).completeBaseName().toStdString(), data_up);
  const std::string target = path.toStdString(), units = exportUnits();
  auto* job = new ExportJob(this, tr("Exporting %1…").arg(QFileInfo(path).fileName()),
                            [mesh, target, units, options](TaskProgress& progress) {
                              const Progress writing = progress.progressFor(1);
                              export_mesh(target, mesh, units, options);
                              writing.update(1, 1, "written");
                              return std::vector<std::string>{target};
                            }, show_dialog);
  connectExportJob(job, tr("Cannot export mesh"));
  return job;
}

ExportJob* MainWindow::exportAnimationAs(const QString& target, const ExportChoices& choices, bool show_dialog) {
#if DEMEA_STUDIO_WITH_MODEL
  if (!session_ || interpolation_ == nullptr || !interpolation_->ready()) {
    showError(tr("No animation to export"),
              tr("choose the two ends of an interpolation in the Interpolation panel first"));
    return nullptr;
  }
  return exportLatentSequence(interpolation_->sequenceLatents(), target, choices, "interpolation", show_dialog);
#else
  (void)target, (void)choices, (void)show_dialog;
  showError(tr("No animation to export"), tr("this build of Studio cannot open models"));
  return nullptr;
#endif
}

ExportJob* MainWindow::exportLatentPathAs(const QString& target, const ExportChoices& choices, bool show_dialog) {
#if DEMEA_STUDIO_WITH_MODEL
  const std::vector<Latent> latents = latent_map_ ? latent_map_->pathLatents() : std::vector<Latent>{};
  if (!session_ || latents.size() < 2) {
    showError(tr("No path to export"), tr("%1: compute the latent map and draw a path on it first (Shift+drag)").arg(target));
    return nullptr;
  }
  return exportLatentSequence(latents, target, choices, "latent-path", show_dialog);
#else
  (void)target, (void)choices, (void)show_dialog;
  showError(tr("No path to export"), tr("this build of Studio cannot open models"));
  return nullptr;
#endif
}

ExportJob* MainWindow::exportLatentSequence(const std::vector<Latent>& latents, const QString& target,
                                            const ExportChoices& choices, const std::string& name, bool show_dialog) {
#if DEMEA_STUDIO_WITH_MODEL
  const auto session = session_;
  const ExportOptions options = to_export_options(choices, session->info().units,
                                                  session->meshTemplate().representative, name, session->info().up);
  const std::string path = target.toStdString();
  auto* job = new ExportJob(this, tr("Exporting %1 frames…").arg(latents.size()),
                            [session, latents, path, options](TaskProgress& progress) {
                              const auto frames = decode_with_progress(*session, latents, progress.progressFor(0));
                              const Progress writing = progress.progressFor(1);
                              return export_animation(path, frames, session->meshTemplate().mesh.F,
                                                      session->info().units, options, &writing);
                            }, show_dialog);
  connectExportJob(job, tr("Cannot export the animation"));
  return job;
#else
  (void)latents, (void)target, (void)choices, (void)name, (void)show_dialog;
  return nullptr;
#endif
}

void MainWindow::connectExportJob(ExportJob* job, const QString& failure_title) {
  connect(job, &ExportJob::finished, this, [this, job](const QStringList& paths) {
    statusBar()->showMessage(tr("Exported %1").arg(paths.size() > 3 ? tr("%1 files").arg(paths.size()) : paths.join(", ")));
    job->deleteLater();
  });
  connect(job, &ExportJob::failed, this, [this, job, failure_title](const QString& message) {
    showError(failure_title, message);
    job->deleteLater();
  });
  connect(job, &ExportJob::cancelled, this, [this, job] {
    statusBar()->showMessage(tr("Export cancelled; nothing was written"));
    job->deleteLater();
  });
}

void MainWindow::exportMeshDialog() {
  ExportDialog dialog(ExportKind::Mesh, "mesh", this);
  if (dialog.exec() == QDialog::Accepted && !dialog.path().isEmpty()) exportMeshAs(dialog.path(), dialog.choices());
}

void MainWindow::exportAnimationDialog() {
  ExportDialog dialog(ExportKind::Animation, "interpolation", this);
  if (dialog.exec() == QDialog::Accepted && !dialog.path().isEmpty())
    exportAnimationAs(dialog.path(), dialog.choices());
}

}  // namespace demea::studio
