#pragma once
// ComparisonWindow: several bundles trained on the same template side by side (File ▸ Add bundle
// to comparison). A grid of views with one shared camera shows each bundle's reconstruction of
// the same input, coloured by per-vertex error on one shared range, with a statistics table, an
// error histogram per bundle and the bundles' training curves. "Evaluate on test split" runs
// demea::evaluate_model for every bundle in a worker thread behind a cancellable progress dialog
// and shows the paper's Table 2 layout (rows models, columns latent sizes: mean ± std), which
// saves as CSV or Markdown through the engine's writer.
#include <QWidget>
#include <memory>
#include <optional>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/core/evaluation.hpp"
#include "demea/geometry/mesh.hpp"

class QChartView;
class QGridLayout;
class QLabel;
class QPushButton;
class QTableWidget;
class QTabWidget;

namespace demea::studio {

class MeshView;
class ModelSession;
class SamplePicker;
class TaskProgress;

class ComparisonWindow : public QWidget {
  Q_OBJECT
 public:
  static constexpr int kHistogramBins = 20;

  explicit ComparisonWindow(QWidget* parent = nullptr);
  ~ComparisonWindow() override;

  // Adds a bundle; refused (false, `failed` emitted) when it cannot be opened or its template
  // differs from the first bundle's.
  bool addBundle(const QString& path);
  void clearBundles();
  int bundleCount() const { return static_cast<int>(entries_.size()); }
  void setDataset(const Dataset* dataset);
  SamplePicker* input() const { return input_; }
  MeshView* view(int bundle) const;

  bool busy() const { return jobs_ > 0; }
  // Per-bundle error statistics of the current input and the shared colour range.
  ErrorStats inputStats(int bundle) const;
  double sharedRange() const { return shared_high_; }
  const std::vector<long long>& histogram(int bundle) const;

  // Starts the test-split evaluation; `headless` skips the progress dialog (self-test, tests).
  bool evaluateTestSplit(bool headless = false);
  // Cancels a running evaluation (what the progress dialog's Cancel does): its results are
  // discarded even if the worker had already finished, and evaluationCancelled() is emitted.
  void cancelEvaluation();
  const std::optional<ErrorTable>& table() const { return table_; }
  bool saveTable(const QString& path);
  QTabWidget* tabs() const { return tabs_; }

 signals:
  void reconstructed();
  void evaluated();
  void evaluationCancelled();
  void failed(const QString& title, const QString& message);

 private:
  struct Entry;
  void reconstructAll();
  void showReconstructions(const std::vector<Vertices>& meshes);
  void layoutGrid();  // places every bundle's view, making one only for a bundle that has none
  void updateStatisticsTable();
  void updateHistogramChart();
  void updateCurveChart();
  void showTable(const ErrorTable& table);
  QString units() const;
  QString bundleLabel(int bundle) const;  // "hand-demea-8 (demea/edl z=8)"

  std::vector<std::unique_ptr<Entry>> entries_;
  const Dataset* dataset_ = nullptr;
  SamplePicker* input_;
  QPushButton *evaluate_, *save_table_;
  QTabWidget* tabs_;
  QWidget* grid_host_;
  QGridLayout* grid_;
  QTableWidget *stats_table_, *paper_table_;
  QLabel* table_note_;
  std::shared_ptr<TaskProgress> evaluation_progress_;  // the running evaluation's, for Cancel
  QChartView *histogram_chart_, *curve_chart_;
  std::optional<ErrorTable> table_;
  double shared_high_ = 0;
  int jobs_ = 0;
  long long generation_ = 0;
};

// Row name of a bundle in the comparison table: "DEMEA", "DEMEA-gl", "CA", "FCED", ...
QString model_row_name(const std::string& model, const std::string& variant);

}  // namespace demea::studio
