#include "main_window.hpp"

#include <functional>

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
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QStatusBar>
#include <QTextBrowser>
#include <QToolBar>
#include <QVBoxLayout>
#include <iostream>

#include "workers/decode_worker.hpp"
#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"
#include "demea/core/install_paths.hpp"
#include "demea/io/mesh_io.hpp"
#include "panels/heatmap_panel.hpp"
#include "panels/latent_panel.hpp"
#include "views/mesh_view.hpp"
#if DEMEA_STUDIO_WITH_MODEL
#include "views/comparison_window.hpp"
#include "editing/edit_controller.hpp"
#include "editing/session_manager.hpp"
#include "panels/interpolation_panel.hpp"
#include "model_session.hpp"
#include "panels/latent_map_panel.hpp"
#include "panels/transfer_panel.hpp"
#include "studio_icons.hpp"
#endif

namespace demea::studio {

namespace {

constexpr int kMaxRecentFiles = 8;
constexpr int kDecodeWaitMs = 8;  // see requestDecode

bool is_bundle_path(const QString& path) { return path.endsWith(".demea", Qt::CaseInsensitive); }

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("DEMEA Studio");
  setWindowIcon(studio_icon(StudioIcon::App));
  setAcceptDrops(true);
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowTabbedDocks);
  view_ = new MeshView(this);
  view_->setObjectName("mainView");
  setCentralWidget(view_);
  buildDocks();
  buildActions();
  frame_label_ = new QLabel(this);
  statusBar()->addPermanentWidget(frame_label_);
  statusBar()->showMessage(tr("Open a model bundle or a mesh (Ctrl+O), or drop one here."));
  connect(view_, &MeshView::vertexHovered, heatmap_, &HeatmapPanel::showVertex);
  connect(view_, &MeshView::vertexClicked, this, [this](int vertex) {
    heatmap_->showVertex(vertex);
    if (vertex >= 0) {
      QString text = tr("Vertex %1").arg(vertex);
      if (heatmap_->errors().size() > vertex)
        text += tr(": error %1").arg(heatmap_->errors()(vertex), 0, 'g', 4);
      statusBar()->showMessage(text);
    }
  });
  buildEditing();  // main_window_editing.cpp
  buildLatentMap();
  buildImageView();
  QSettings settings;
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray());
  if (!settings.contains("window/geometry")) resize(1400, 900);
}

MainWindow::~MainWindow() {
  worker_.reset();
#if DEMEA_STUDIO_WITH_MODEL
  delete sessions_;  // before the controller it saves from
  sessions_ = nullptr;
  delete edit_;
  edit_ = nullptr;
#endif
}

QDockWidget* MainWindow::dock(const QString& name) const { return findChild<QDockWidget*>(name); }

void MainWindow::showError(const QString& title, const QString& message) {
  last_error_ = message;
  statusBar()->showMessage(title + ": " + message);
  if (headless_)
    std::cerr << title.toStdString() << ": " << message.toStdString() << "\n";
  else
    QMessageBox::warning(this, title, message);
}

bool MainWindow::openFile(const QString& path) {
  if (path.endsWith(".demea-session", Qt::CaseInsensitive)) return openSession(path);  // from a file manager
  return is_bundle_path(path) ? openBundle(path) : openMesh(path);
}

bool MainWindow::openMesh(const QString& path) {
  TriMesh mesh;
  try {
    mesh = load_mesh(path.toStdString());
  } catch (const std::exception& e) {
    showError(tr("Cannot open mesh"), QString::fromStdString(e.what()));
    return false;
  }
  worker_.reset();
  session_.reset();
#if DEMEA_STUDIO_WITH_MODEL
  edit_->setSession(nullptr);
  sessions_->documentChanged();
  interpolation_->setSession(nullptr);
  transfer_->setSession(nullptr);
  latent_map_->setSession(nullptr);
#endif
  mesh_ = std::move(mesh);
  document_path_ = path;
  resetImageView();
  heatmap_->clearReference();
  view_->setOrientation(UpDirection{}, UpDirection{2, 1});
  view_->setMesh(mesh_);
  view_->setGhost(mesh_);
  graph_action_->setChecked(false);
  ghost_action_->setChecked(false);
  latent_->setStats({});
  latent_->setEnabled(false);
  updateFacts();
  setWindowTitle(tr("%1[*] — DEMEA Studio").arg(QFileInfo(path).fileName()));
  statusBar()->showMessage(tr("Opened %1: %2 vertices, %3 triangles")
                               .arg(path).arg(mesh_.num_vertices()).arg(mesh_.num_faces()));
  addRecentFile(path);
  return true;
}

bool MainWindow::openBundle(const QString& path) {
#if DEMEA_STUDIO_WITH_MODEL
  std::shared_ptr<ModelSession> session;
  try {
    session = ModelSession::open(path.toStdString());
  } catch (const std::exception& e) {
    showError(tr("Cannot open model"), QString::fromStdString(e.what()));
    return false;
  }
  worker_.reset();
  session_ = session;
  worker_ = std::make_unique<DecodeWorker>([session](const std::vector<float>& z) { return session->decode(z); });
  connect(worker_.get(), &DecodeWorker::decoded, this,
          [this](const Vertices& V, const std::vector<float>& latent, long long, double ms) {
            showDecoded(V, latent);
            frame_label_->setText(tr("decode %1 ms").arg(ms, 0, 'f', 1));
          });
  connect(worker_.get(), &DecodeWorker::failed, this,
          [this](const QString& message) { showError(tr("Decoding failed"), message); });
  const MeshTemplate& t = session->meshTemplate();
  mesh_ = t.mesh;
  document_path_ = path;
  resetImageView();
  heatmap_->clearReference();
  heatmap_->setUnits(QString::fromStdString(session->info().units));
  // A Z-up character stands rather than lies on its side, and faces the front view.
  view_->setOrientation(session->info().up, session->front());
  view_->setMesh(TriMesh{session->decode(session->meanLatent()), t.mesh.F});
  view_->setGhost(t.mesh);
  if (session->hasGraph()) view_->setGraph(session->deformedNodes(session->meanLatent()), t.graph.edges);
  else view_->setGraph(Vertices(0, 3), {});
  latent_->setEnabled(true);
  latent_->setStats(session->stats());
  // Decode the mean once more on the worker: the worker thread's first decode is slow (LibTorch's
  // per-thread set-up), and with it the first slider move froze the UI for 107 ms (measured).
  worker_->request(session->meanLatent());
  interpolation_->setSession(session);
  transfer_->setSession(session);
  latent_map_->setSession(session);
  edit_->setSession(session);
  sessions_->documentChanged();
  updateFacts();
  setWindowTitle(tr("%1[*] — DEMEA Studio").arg(QFileInfo(path).fileName()));
  statusBar()->showMessage(tr("Opened model %1 (%2)").arg(path, session->displayName()));
  addRecentFile(path);
  updateDatasetOffer();
  return true;
#else
  showError(tr("Cannot open model"),
            tr("%1: this build of DEMEA Studio was made without the engine's model library "
               "(demea_nn), so it opens mesh files only").arg(path));
  return false;
#endif
}

void MainWindow::requestDecode(const std::vector<float>& z) {
  if (!worker_) return;
  worker_->request(z);
  // Frame pacing: the demo models decode in about a millisecond. Waiting that long (at most
  // kDecodeWaitMs) shows the new mesh in the same turn of the event loop as the slider's move
  // instead of a turn later. A slower decode, or one still busy with an older request, simply
  // arrives later through the event loop.
  if (worker_->waitForIdle(kDecodeWaitMs)) worker_->deliverPending();
}

void MainWindow::showDecoded(const Vertices& V, const std::vector<float>& latent) {
#if DEMEA_STUDIO_WITH_MODEL
  // The edit controller draws the mesh with the graph of the latent that was decoded, and only
  // while that latent is still the pose being edited.
  edit_->showDecoded(V, latent);
#else
  (void)latent;
  view_->setPositions(V);
  heatmap_->refresh();
#endif
}

bool MainWindow::loadReference(const QString& path) {
  try {
    heatmap_->setReference(load_mesh(path.toStdString(), template_vertex_order()), QFileInfo(path).fileName());
  } catch (const std::exception& e) {
    showError(tr("Cannot use ground truth"), QString::fromStdString(e.what()));
    return false;
  }
  return true;
}

bool MainWindow::openDataset(const QString& dir) {
  try {
    dataset_.emplace(Dataset::open(dir.toStdString()));
  } catch (const std::exception& e) {
    showError(tr("Cannot open dataset"), QString::fromStdString(e.what()));
    return false;
  }
  if (dataset_offer_) dataset_offer_->hide();
  const auto samples = static_cast<int>(dataset_->test().samples());
  sample_label_->setText(tr("%1: %2 test samples, %3 vertices, units %4")
                             .arg(dir).arg(samples).arg(dataset_->test().vertices())
                             .arg(QString::fromStdString(dataset_->meta().units)));
  heatmap_->setUnits(QString::fromStdString(dataset_->meta().units));
  sample_index_->setEnabled(samples > 0);
  sample_index_->setRange(0, std::max(0, samples - 1));
  if (!session_) {
    mesh_ = dataset_->template_mesh();
    view_->setMesh(mesh_);
    view_->setGhost(mesh_);
  }
#if DEMEA_STUDIO_WITH_MODEL
  interpolation_->setDataset(&*dataset_);
  transfer_->setDataset(&*dataset_);
  latent_map_->setDataset(&*dataset_);
  if (comparison_) comparison_->setDataset(&*dataset_);
#endif
  if (samples > 0) showTestSample(sample_index_->value());
  return true;
}

bool MainWindow::showTestSample(int index) {
  if (!dataset_ || index < 0 || index >= dataset_->test().samples()) return false;
  const Vertices truth = dataset_->test().sample_vertices(index);
  const Faces& F = session_ ? mesh_.F : dataset_->template_mesh().F;
  if (truth.rows() != view_->vertexCount()) {
    showError(tr("Cannot show test sample"),
              tr("the dataset's samples have %1 vertices, the open model has %2")
                  .arg(truth.rows()).arg(view_->vertexCount()));
    return false;
  }
  try {
#if DEMEA_STUDIO_WITH_MODEL
    if (session_ && reconstruct_->isChecked()) {
      latent_->blockSignals(true);
      latent_->setLatent(session_->encode(truth));
      latent_->blockSignals(false);
      view_->setPositions(session_->decode(latent_->latent()));
      edit_->adoptLatent(latent_->latent(), tr("Show test sample %1").arg(index));
    } else if (session_) {
      edit_->showTruth(truth);
    } else {
      view_->setPositions(truth);
    }
#else
    view_->setPositions(truth);
#endif
    heatmap_->setReference(TriMesh{truth, F}, tr("test sample %1").arg(index));
  } catch (const std::exception& e) {
    showError(tr("Cannot show test sample"), QString::fromStdString(e.what()));
    return false;
  }
  const auto& labels = dataset_->meta().test_labels;
  QString label = tr("Test sample %1").arg(index);
  if (static_cast<size_t>(index) < labels.size())
    label += QString(" (%1 / %2 / frame %3)")
                 .arg(QString::fromStdString(labels[static_cast<size_t>(index)].identity),
                      QString::fromStdString(labels[static_cast<size_t>(index)].sequence))
                 .arg(labels[static_cast<size_t>(index)].frame);
  statusBar()->showMessage(label + " — " + heatmap_->statisticsLine());
  return true;
}

void MainWindow::encodeMeshFile() {
#if DEMEA_STUDIO_WITH_MODEL
  if (!session_) return;
  const QString path = QFileDialog::getOpenFileName(this, tr("Mesh to encode"), QString(), kMeshFilter);
  if (path.isEmpty()) return;
  try {
    const TriMesh mesh = load_mesh(path.toStdString(), template_vertex_order());
    if (mesh.num_vertices() != session_->meshTemplate().mesh.num_vertices())
      throw Error(path.toStdString(), "has " + std::to_string(mesh.num_vertices()) +
                                          " vertices, the model's template has " +
                                          std::to_string(session_->meshTemplate().mesh.num_vertices()));
    latent_->setLatent(session_->encode(mesh.V));
    heatmap_->setReference(mesh, QFileInfo(path).fileName());
  } catch (const std::exception& e) {
    showError(tr("Cannot encode mesh"), QString::fromStdString(e.what()));
  }
#endif
}

void MainWindow::encodeTestSample() {
  if (!dataset_) {
    showError(tr("No test set"), tr("open a dataset folder first (File ▸ Open dataset folder)"));
    return;
  }
  bool ok = false;
  const int index = QInputDialog::getInt(this, tr("Encode test sample"), tr("Test sample index"),
                                         sample_index_->value(), 0, sample_index_->maximum(), 1, &ok);
  if (ok) sample_index_->setValue(index), showTestSample(index);
}

bool MainWindow::exportMesh(const QString& path) {
  if (!view_->hasMesh()) return false;
  try {
    const std::string units = session_ ? session_->info().units : dataset_ ? dataset_->meta().units : "m";
    save_mesh_in_units(path.toStdString(), TriMesh{view_->positions(), mesh_.F}, units);
  } catch (const std::exception& e) {
    showError(tr("Cannot export mesh"), QString::fromStdString(e.what()));
    return false;
  }
  statusBar()->showMessage(tr("Saved %1").arg(path));
  return true;
}

void MainWindow::saveScreenshotDialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save screenshot"), "demea.png", tr("PNG (*.png)"));
  if (path.isEmpty()) return;
  QString error;
  if (!view_->saveScreenshot(path, &error)) showError(tr("Cannot save screenshot"), error);
}

#if DEMEA_STUDIO_WITH_MODEL
namespace {

QString fact_text(const nlohmann::json& value) {
  if (value.is_string()) return QString::fromStdString(value.get<std::string>());
  if (value.is_array()) {
    QStringList items;
    for (const auto& item : value) items << fact_text(item);
    return items.join(", ");
  }
  return QString::fromStdString(value.dump());
}

// The bundle's dataset facts as rows: provenance one field per row, and whether the folder the
// model was trained from is on this machine.
template <class Row>
QString dataset_fact_rows(const nlohmann::json& dataset, const Row& row) {
  QString html;
  for (const auto& [key, value] : dataset.items()) {
    if (key == "provenance" && value.is_object()) {
      for (const auto& [field, text] : value.items())
        html += row(QObject::tr("Provenance: %1").arg(QString::fromStdString(field).replace('_', ' ')), fact_text(text));
    } else if (key == "dir" && value.is_string()) {
      const QString dir = fact_text(value);
      html += row(QObject::tr("Dataset folder"),
                  QFileInfo::exists(QDir(dir).filePath("meta.json")) ? dir : QObject::tr("%1 (not on this machine)").arg(dir));
    } else {
      html += row(QObject::tr("Dataset %1").arg(QString::fromStdString(key).replace('_', ' ')), fact_text(value));
    }
  }
  return html;
}

}  // namespace
#endif

void MainWindow::updateFacts() {
  QString html;
#if DEMEA_STUDIO_WITH_MODEL
  if (session_) {
    const BundleInfo& info = session_->info();
    auto row = [](const QString& key, const QString& value) {
      return QString("<tr><td><b>%1</b></td><td>%2</td></tr>").arg(key, value.toHtmlEscaped());
    };
    html += "<table cellspacing='3'>";
    html += row(tr("File"), QFileInfo(QString::fromStdString(session_->path())).fileName());
    html += row(tr("Model"), QString::fromStdString(info.model + (info.variant.empty() ? "" : " / " + info.variant)));
    html += row(tr("Convolution"), QString::fromStdString(info.conv));
    html += row(tr("Latent size"), QString::number(info.latent));
    html += row(tr("Units"), QString::fromStdString(info.units));
    html += row(tr("Vertices"), QString::number(session_->meshTemplate().mesh.num_vertices()));
    html += row(tr("ED nodes"), session_->hasGraph() ? QString::number(session_->meshTemplate().graph.num_nodes()) : "—");
    if (info.dataset.is_object()) html += dataset_fact_rows(info.dataset, row);
    // Groups such as the artifact figures, or a region's figures inside "regions", become one row
    // per field, never raw JSON.
    const std::function<void(const QString&, const nlohmann::json&)> add_figures = [&](const QString& name,
                                                                                       const nlohmann::json& value) {
      if (!value.is_object()) {
        html += row(name, fact_text(value));
        return;
      }
      for (const auto& [field, figure] : value.items())
        add_figures(name + " " + QString::fromStdString(field).replace('_', ' '), figure);
    };
    if (info.test_errors.is_object())
      for (const auto& [key, value] : info.test_errors.items())
        add_figures(tr("Test %1").arg(QString::fromStdString(key).replace('_', ' ')), value);
    html += "</table>";
  }
#endif
  if (html.isEmpty() && view_->hasMesh())
    html = tr("<p><b>Mesh</b> %1<br>%2 vertices, %3 triangles</p><p>Open a model bundle (.demea) for "
              "the latent space.</p>")
               .arg(QFileInfo(document_path_).fileName().toHtmlEscaped())
               .arg(mesh_.num_vertices()).arg(mesh_.num_faces());
  if (html.isEmpty()) html = tr("<p>No model open.</p>");
  facts_->setHtml(html);
}

namespace {
// The shipped bundles Studio offers first, in this order: the body character to pose, then the
// hand, the smallest demo, then the face with its expressions. Any other shipped bundle follows by
// name.
const char* const kOfferedModels[] = {"body-demea-32.demea", "hand-demea-8.demea", "face-demea-8.demea"};

QString shipped_models_dir() {
  try {
    return QString::fromStdString(resource_dir()) + "/models";
  } catch (const Error&) {
    return {};  // no share/demea beside this program: nothing is installed
  }
}
}  // namespace

QStringList MainWindow::demoModelPaths() {
  const QString dir = shipped_models_dir();
  if (dir.isEmpty()) return {};
  QStringList names;
  for (const char* name : kOfferedModels)
    if (QFileInfo::exists(QDir(dir).filePath(name))) names << name;
  for (const QString& name : QDir(dir).entryList({"*.demea"}, QDir::Files, QDir::Name))
    if (!names.contains(name)) names << name;
  QStringList paths;
  for (const QString& name : names) paths << QDir(dir).filePath(name);
  return paths;
}

QString MainWindow::demoModelPath() {
  const QStringList paths = demoModelPaths();
  return paths.isEmpty() ? QString() : paths.first();
}

QString MainWindow::shippedModelPath(const QString& file_name) {
  const QString dir = shipped_models_dir();
  return !dir.isEmpty() && QFileInfo::exists(QDir(dir).filePath(file_name)) ? QDir(dir).filePath(file_name) : QString();
}

void MainWindow::openDefaultDocument() {
  const QString demo = demoModelPath();
  if (!demo.isEmpty() && openBundle(demo)) return;
  view_->setCaption(tr("No demo model installed. Open a model bundle or a mesh with Ctrl+O, or drop one here."));
}

void MainWindow::addRecentFile(const QString& path) {
  QSettings settings;
  QStringList files = settings.value("recentFiles").toStringList();
  const QString absolute = QFileInfo(path).absoluteFilePath();
  files.removeAll(absolute);
  files.prepend(absolute);
  while (files.size() > kMaxRecentFiles) files.removeLast();
  settings.setValue("recentFiles", files);
  updateRecentMenu();
  view_->setCaption({});
}

void MainWindow::updateRecentMenu() {
  recent_menu_->clear();
  const QStringList files = QSettings().value("recentFiles").toStringList();
  for (int i = 0; i < files.size(); ++i) {
    const QString path = files[i];
    auto* action = recent_menu_->addAction(QString("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()), this,
                                           [this, path] { openFile(path); });
    action->setToolTip(path);
  }
  recent_menu_->setEnabled(!files.isEmpty());
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
  for (const QUrl& url : event->mimeData()->urls())
    if (url.isLocalFile()) {
      openFile(url.toLocalFile());
      break;
    }
}

void MainWindow::closeEvent(QCloseEvent* event) {
#if DEMEA_STUDIO_WITH_MODEL
  if (isWindowModified() && !headless_) {
    const auto answer = QMessageBox::question(this, tr("Unsaved edits"), tr("Save the editing session before closing?"),
                                              QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    if (answer == QMessageBox::Cancel) return event->ignore();
    if (answer == QMessageBox::Save) {
      if (sessions_->sessionPath().isEmpty()) saveSessionDialog();
      else saveSession(sessions_->sessionPath());
      if (isWindowModified()) return event->ignore();  // not saved: stay open
    }
  }
#endif
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  QMainWindow::closeEvent(event);
}

}  // namespace demea::studio
