#pragma once
// The Studio main window: a central MeshView, dock panels (bundle facts, latent space, heatmap,
// test set), menus, toolbar, status bar, recent files and persistent settings.
#include <QMainWindow>
#include <memory>
#include <optional>

#include "demea/data/dataset.hpp"
#include "demea/data/dataset_recipe.hpp"
#include "demea/core/latent_ops.hpp"
#include "demea/geometry/mesh.hpp"
#include "export_choices.hpp"

class QAction;
class QDockWidget;
class QLabel;
class QMenu;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QCheckBox;
class QTextBrowser;
class QVBoxLayout;

namespace demea::studio {

// File-dialog filter for every mesh format the engine reads.
inline constexpr const char* kMeshFilter =
    "Meshes (*.obj *.ply *.off *.stl *.glb *.gltf *.fbx *.dae);;All files (*)";

class ComparisonWindow;
class DatasetRegenerationJob;
class DecodeWorker;
class ExportJob;
class EditController;
class SessionManager;
class SolverPanel;
class TimelinePanel;
class HeatmapPanel;
class ImageEncodeJob;
class ImagePanel;
struct ImageFrames;
class InterpolationPanel;
class TransferPanel;
class LatentPanel;
class LatentMapPanel;
class MeshView;
class ModelSession;
class NewCharacterModelDialog;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  // Opens a bundle (.demea), an editing session (.demea-session) or a mesh file by extension. Shows a message box and returns false
  // when the file cannot be opened; the previous document stays.
  bool openFile(const QString& path);
  bool openMesh(const QString& path);
  bool openBundle(const QString& path);
  bool openDataset(const QString& dir);
  // A model whose test set is missing, with a provenance that says how it was generated: starts
  // regenerating it into `dir` (empty: regeneratedDatasetDir()) in the background behind a
  // progress dialog with Cancel, and opens it when done. False when there is nothing to
  // regenerate or a regeneration runs.
  bool regenerateDataset(const QString& dir = {});
  bool regeneratingDataset() const;
  // <user data folder>/datasets/<recipe's folder name>; empty unless the model's test set is missing
  // and can be regenerated.
  QString regeneratedDatasetDir() const;
  bool loadReference(const QString& path);
  // Shows test sample `index` (reconstructed through the model when one is open) with the
  // sample itself as the heatmap's ground truth.
  bool showTestSample(int index);
  bool exportMesh(const QString& path);
  // File > Export mesh / Export animation (main_window_export.cpp): writes the shown mesh, or the
  // Interpolation panel's sequence, with the dialog's choices as an ExportJob (a progress dialog
  // with Cancel unless show_dialog is false); nullptr after a message when there is nothing to export.
  ExportJob* exportMeshAs(const QString& path, const ExportChoices& choices, bool show_dialog = true);
  ExportJob* exportAnimationAs(const QString& target, const ExportChoices& choices, bool show_dialog = true);
  // The path drawn on the Latent map dock as an animation, one frame per path frame, the same way.
  ExportJob* exportLatentPathAs(const QString& target, const ExportChoices& choices, bool show_dialog = true);
  // Image-to-mesh reconstruction (issue 14, main_window_image.cpp), with a bundle whose
  // imageModel() is set: a depth or RGB PNG, or a folder of them (sorted by name) as a sequence,
  // is encoded in the background (status bar progress with Cancel); the Input image dock shows the
  // frame, the view its reconstruction, the heatmap its ground truth when an image set
  // (images.json) names the sample. False after a dialog naming the file (no image model, wrong
  // modality, not a PNG, no frames); true once encoding started.
  bool openImage(const QString& path);
  bool openImageSequence(const QString& dir);
  bool encodingImages() const;
  void cancelImageEncoding();
  ImagePanel* imagePanel() const { return image_panel_; }
  // The frames of the last finished encoding (nullptr before one) and their latents smoothed with
  // the panel's alpha (demea::smooth_latents), one per frame.
  const ImageFrames* imageFrames() const { return image_frames_.get(); }
  const std::vector<Latent>& imageLatents() const { return image_latents_; }
  // Shows frame `frame` of the open image or sequence: its input and the decode of its smoothed latent.
  bool showImageFrame(int frame);
  // The smoothed sequence as an animation through the sequence export (as exportLatentPathAs).
  ExportJob* exportImageSequenceAs(const QString& target, const ExportChoices& choices, bool show_dialog = true);
  // Editing sessions (.demea-session): false after a dialog naming the file.
  bool saveSession(const QString& path);
  bool openSession(const QString& path);
  // The session's keyframes as an animation: one .glb (morph targets) or OBJ frames in a folder.
  // Runs in the background; lastKeyframeExport() lists the files once done.
  void exportKeyframes(const QString& target);
  // File > Export edit history: the poses of the undo history (EditController::historyPoses), one
  // frame per step, with the dialog's choices as an ExportJob; nullptr after a message when the
  // history has fewer than two poses.
  ExportJob* exportEditHistoryAs(const QString& target, const ExportChoices& choices, bool show_dialog = true);
  const std::vector<std::string>& lastKeyframeExport() const { return last_export_; }
  TimelinePanel* timelinePanel() const { return timeline_; }
  // After a crash: asks Restore or Discard for the autosave left behind; true if restored.
  bool offerRecovery();
  // Opens the shipped demo model, or shows a hint when none is installed.
  void openDefaultDocument();

  MeshView* view() const { return view_; }
  HeatmapPanel* heatmapPanel() const { return heatmap_; }
  LatentPanel* latentPanel() const { return latent_; }
  DecodeWorker* decodeWorker() const { return worker_.get(); }
  // Editing the pose with ED handles and its editing sessions (nullptr without the model library).
  EditController* editController() const { return edit_; }
  SessionManager* sessionManager() const { return sessions_; }
  // Model-only panels (nullptr in a build without the engine's model library).
  InterpolationPanel* interpolationPanel() const { return interpolation_; }
  TransferPanel* transferPanel() const { return transfer_; }
  LatentMapPanel* latentMapPanel() const { return latent_map_; }
  // The comparison window, created on first use (nullptr without the model library).
  ComparisonWindow* comparisonWindow();
  // Adds a bundle to the comparison window and shows it; false when refused.
  bool addBundleToComparison(const QString& path);
  // File > New model from character: the dialog, created on first use (nullptr without the model
  // library); the bundle it builds opens here.
  NewCharacterModelDialog* newCharacterModelDialog();
  bool hasModel() const { return static_cast<bool>(session_); }
  const ModelSession* session() const { return session_.get(); }
  const std::optional<Dataset>& dataset() const { return dataset_; }
  // The open bundle or mesh file.
  const QString& documentPath() const { return document_path_; }
  QDockWidget* dock(const QString& name) const;
  // When set, errors are written to stderr instead of being shown in a modal dialog.
  void setHeadless(bool headless) { headless_ = headless; }
  // The last error shown (for tests and the self-test).
  const QString& lastError() const { return last_error_; }
  // The shipped bundles in the order Studio offers them (the body character first, then the hand);
  // demoModelPath is the first, the one a new user sees; shippedModelPath one by file name ("" when
  // not shipped).
  static QStringList demoModelPaths();
  static QString demoModelPath();
  static QString shippedModelPath(const QString& file_name);

 protected:
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildActions();
  void buildDocks();
  void buildModelDocks();
  void showError(const QString& title, const QString& message);
  void addRecentFile(const QString& path);
  void updateRecentMenu();
  void updateFacts();
  // The test-set dock's offer to regenerate a missing test set (main_window_dataset.cpp).
  void buildDatasetOffer(QWidget* parent, QVBoxLayout* layout);
  // After a bundle opens: opens an earlier regenerated test set, or shows the offer when the set is missing.
  void updateDatasetOffer();
  std::optional<DatasetRecipe> missingDatasetRecipe() const;
  void showDecoded(const Vertices& V, const std::vector<float>& latent);
  void buildEditing();
  void buildLatentMap();  // main_window_latent_map.cpp
  void buildImageView();  // main_window_image.cpp
  // A new document: drops the image frames and enables File ▸ Open image for an image bundle only.
  void resetImageView();
  bool openImageFrames(const std::vector<std::string>& frames, const QString& source);
  void imagesEncoded(std::shared_ptr<const ImageFrames> frames);
  ExportJob* exportLatentSequence(const std::vector<Latent>& latents, const QString& target, const ExportChoices& choices,
                                  const std::string& name, bool show_dialog);
  void requestDecode(const std::vector<float>& z);
  void encodeMeshFile();
  void encodeTestSample();
  void saveScreenshotDialog();
  void saveSessionDialog();
  void exportMeshDialog();
  void exportAnimationDialog();
  void connectExportJob(ExportJob* job, const QString& failure_title);
  std::string exportUnits() const;  // the open model's or dataset's units

  MeshView* view_ = nullptr;
  HeatmapPanel* heatmap_ = nullptr;
  LatentPanel* latent_ = nullptr;
  InterpolationPanel* interpolation_ = nullptr;
  TransferPanel* transfer_ = nullptr;
  LatentMapPanel* latent_map_ = nullptr;
  SolverPanel* solver_panel_ = nullptr;
  EditController* edit_ = nullptr;
  SessionManager* sessions_ = nullptr;
  TimelinePanel* timeline_ = nullptr;
  std::vector<std::string> last_export_;
  ComparisonWindow* comparison_ = nullptr;
  NewCharacterModelDialog* new_character_ = nullptr;
  QTextBrowser* facts_ = nullptr;
  QSpinBox* sample_index_ = nullptr;
  QCheckBox* reconstruct_ = nullptr;
  QLabel* sample_label_ = nullptr;
  QWidget* dataset_offer_ = nullptr;
  QLabel* dataset_offer_label_ = nullptr;
  DatasetRegenerationJob* regeneration_ = nullptr;
  QLabel* frame_label_ = nullptr;
  QMenu* recent_menu_ = nullptr;
  QAction *wireframe_action_ = nullptr, *graph_action_ = nullptr, *ghost_action_ = nullptr;
  QAction* handles_action_ = nullptr;
  QAction *open_image_action_ = nullptr, *open_image_sequence_action_ = nullptr;
  ImagePanel* image_panel_ = nullptr;
  ImageEncodeJob* image_job_ = nullptr;
  QProgressBar* image_progress_ = nullptr;
  QPushButton* image_cancel_ = nullptr;
  std::shared_ptr<const ImageFrames> image_frames_;
  std::vector<Latent> image_latents_;  // smoothed
  QString image_source_;  // the image or folder being encoded or shown
  std::shared_ptr<ModelSession> session_;
  std::unique_ptr<DecodeWorker> worker_;
  std::optional<Dataset> dataset_;
  TriMesh mesh_;  // connectivity and positions of the plain mesh document
  QString document_path_, last_error_;
  bool headless_ = false;
};

}  // namespace demea::studio
