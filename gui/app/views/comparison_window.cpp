#include "views/comparison_window.hpp"

#include <QChart>
#include <QChartView>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLegend>
#include <QLineSeries>
#include <QPointer>
#include <QProgressDialog>
#include <QPushButton>
#include <QSplitter>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QValueAxis>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "workers/async_task.hpp"
#include "demea/geometry/metrics.hpp"
#include "views/mesh_view.hpp"
#include "model_session.hpp"
#include "panels/sample_picker.hpp"
#include "studio_icons.hpp"

namespace demea::studio {

struct ComparisonWindow::Entry {
  ~Entry() { delete view; }  // a child of the grid's host: deleting it also takes it out of the grid
  std::shared_ptr<ModelSession> session;
  MeshView* view = nullptr;
  Eigen::VectorXd errors;
  ErrorStats stats;
  std::vector<long long> histogram;
};

namespace {

QTableWidgetItem* cell(const QString& text, bool bold = false) {
  auto* item = new QTableWidgetItem(text);
  item->setFlags(Qt::ItemIsSelectable | Qt::ItemIsEnabled);
  if (bold) {
    QFont font = item->font();
    font.setBold(true);
    item->setFont(font);
  }
  return item;
}

QChartView* make_chart_view(QWidget* parent, const QString& title) {
  auto* chart = new QChart;
  chart->setTitle(title);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  auto* view = new QChartView(chart, parent);
  view->setRenderHint(QPainter::Antialiasing);
  return view;
}

void reset_chart(QChart* chart) {
  chart->removeAllSeries();
  for (QAbstractAxis* axis : chart->axes()) {
    chart->removeAxis(axis);  // hands the axis back to the caller (LeakSanitizer)
    delete axis;
  }
}

QValueAxis* value_axis(const QString& title, double low, double high, const char* format = "%.3g") {
  auto* axis = new QValueAxis;
  axis->setTitleText(title);
  axis->setRange(low, high);
  axis->setLabelFormat(format);
  return axis;
}

QColor bundle_color(int index) {
  static const QColor colors[] = {QColor(31, 119, 180), QColor(255, 127, 14), QColor(44, 160, 44),
                                  QColor(214, 39, 40),  QColor(148, 103, 189), QColor(140, 86, 75)};
  return colors[index % 6];
}

}  // namespace

QString model_row_name(const std::string& model, const std::string& variant) {
  QString name = QString::fromStdString(model).toUpper();
  if (!variant.empty() && variant != "edl") name += "-" + QString::fromStdString(variant);
  return name;
}

ComparisonWindow::ComparisonWindow(QWidget* parent) : QWidget(parent, Qt::Window) {
  setObjectName("comparisonWindow");
  setWindowTitle(tr("Compare bundles — DEMEA Studio"));
  resize(1200, 800);
  auto* layout = new QVBoxLayout(this);
  auto* bar = new QHBoxLayout;
  auto* add = new QPushButton(studio_icon(StudioIcon::Open), tr("Add bundle…"), this);
  auto* clear = new QPushButton(tr("Remove all"), this);
  input_ = new SamplePicker(tr("Input"), this);
  input_->setObjectName("comparisonInput");
  evaluate_ = new QPushButton(tr("Evaluate on test split"), this);
  evaluate_->setObjectName("evaluateTestSplit");
  save_table_ = new QPushButton(tr("Save table…"), this);
  save_table_->setEnabled(false);
  bar->addWidget(add);
  bar->addWidget(clear);
  bar->addWidget(input_, 1);
  bar->addWidget(evaluate_);
  bar->addWidget(save_table_);
  layout->addLayout(bar);

  tabs_ = new QTabWidget(this);
  auto* split = new QSplitter(Qt::Vertical, tabs_);
  grid_host_ = new QWidget(split);
  grid_ = new QGridLayout(grid_host_);
  grid_->setContentsMargins(0, 0, 0, 0);
  grid_->setSpacing(2);
  stats_table_ = new QTableWidget(0, 6, split);
  stats_table_->setObjectName("comparisonStatistics");
  stats_table_->setHorizontalHeaderLabels({tr("Bundle"), tr("Model"), tr("Mean"), tr("Std"), tr("Median"), tr("Max")});
  stats_table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  stats_table_->verticalHeader()->hide();
  split->addWidget(grid_host_);
  split->addWidget(stats_table_);
  split->setStretchFactor(0, 4);
  split->setStretchFactor(1, 1);
  split->setSizes({560, 140});
  tabs_->addTab(split, tr("Reconstructions"));

  auto* table_page = new QWidget(tabs_);
  auto* table_layout = new QVBoxLayout(table_page);
  paper_table_ = new QTableWidget(0, 0, table_page);
  paper_table_->setObjectName("testSplitTable");
  paper_table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_note_ = new QLabel(tr("Open a dataset and press “Evaluate on test split”."), table_page);
  table_note_->setWordWrap(true);
  table_layout->addWidget(paper_table_, 1);
  table_layout->addWidget(table_note_);
  tabs_->addTab(table_page, tr("Test split (Table 2)"));
  histogram_chart_ = make_chart_view(tabs_, tr("Per-vertex error of the input"));
  tabs_->addTab(histogram_chart_, tr("Error histogram"));
  curve_chart_ = make_chart_view(tabs_, tr("Training curves"));
  tabs_->addTab(curve_chart_, tr("Training curves"));
  layout->addWidget(tabs_, 1);

  connect(add, &QPushButton::clicked, this, [this] {
    const QStringList paths = QFileDialog::getOpenFileNames(this, tr("Bundles to compare"), QString(),
                                                            tr("Model bundles (*.demea)"));
    for (const QString& path : paths) addBundle(path);
  });
  connect(clear, &QPushButton::clicked, this, &ComparisonWindow::clearBundles);
  connect(input_, &SamplePicker::changed, this, &ComparisonWindow::reconstructAll);
  connect(input_, &SamplePicker::refused, this, [this](const QString& m) { emit failed(tr("Cannot use mesh"), m); });
  connect(evaluate_, &QPushButton::clicked, this, [this] { evaluateTestSplit(); });
  connect(save_table_, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save table"), "table.md",
                                                      tr("Markdown (*.md);;CSV (*.csv)"));
    if (!path.isEmpty()) saveTable(path);
  });
}

ComparisonWindow::~ComparisonWindow() = default;

bool ComparisonWindow::addBundle(const QString& path) {
  std::shared_ptr<ModelSession> session;
  try {
    session = ModelSession::open(path.toStdString());
  } catch (const std::exception& e) {
    emit failed(tr("Cannot add bundle"), QString::fromStdString(e.what()));
    return false;
  }
  if (!entries_.empty()) {
    const TriMesh& first = entries_.front()->session->meshTemplate().mesh;
    const TriMesh& mesh = session->meshTemplate().mesh;
    if (mesh.num_vertices() != first.num_vertices() || mesh.F != first.F) {
      emit failed(tr("Cannot add bundle"),
                  tr("%1: its template (%2 vertices) differs from the first bundle's (%3 vertices); "
                     "compare bundles trained on the same template")
                      .arg(path).arg(mesh.num_vertices()).arg(first.num_vertices()));
      return false;
    }
  }
  auto entry = std::make_unique<Entry>();
  entry->session = session;
  entries_.push_back(std::move(entry));
  input_->setVertexCount(session->meshTemplate().mesh.num_vertices());
  layoutGrid();
  updateCurveChart();
  reconstructAll();
  return true;
}

void ComparisonWindow::clearBundles() {
  ++generation_;
  entries_.clear();
  layoutGrid();
  updateStatisticsTable();
  updateHistogramChart();
  updateCurveChart();
}

void ComparisonWindow::setDataset(const Dataset* dataset) {
  dataset_ = dataset;
  input_->setDataset(dataset);
  if (dataset && dataset->test().samples() > 0 && !input_->mesh()) input_->chooseSample(0);
}

MeshView* ComparisonWindow::view(int bundle) const { return entries_[static_cast<size_t>(bundle)]->view; }
ErrorStats ComparisonWindow::inputStats(int bundle) const { return entries_[static_cast<size_t>(bundle)]->stats; }
const std::vector<long long>& ComparisonWindow::histogram(int bundle) const {
  return entries_[static_cast<size_t>(bundle)]->histogram;
}

QString ComparisonWindow::bundleLabel(int bundle) const {
  const ModelSession& session = *entries_[static_cast<size_t>(bundle)]->session;
  return QString("%1 (%2)").arg(QFileInfo(QString::fromStdString(session.path())).completeBaseName(), session.displayName());
}

QString ComparisonWindow::units() const {
  if (dataset_) return QString::fromStdString(dataset_->meta().units);
  return entries_.empty() ? QString("m") : QString::fromStdString(entries_.front()->session->info().units);
}

void ComparisonWindow::layoutGrid() {
  // Only a new bundle gets a new view: each view is a GL context whose first frame compiles its
  // shaders (about 70 ms on llvmpipe), so remaking them all made adding the n-th bundle cost n of them.
  for (const auto& entry : entries_)
    if (entry->view) grid_->removeWidget(entry->view);
  const int n = static_cast<int>(entries_.size());
  const int columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))));
  for (int i = 0; i < n; ++i) {
    Entry& entry = *entries_[static_cast<size_t>(i)];
    if (!entry.view) {
      entry.view = new MeshView(grid_host_);
      entry.view->setOrientation(entry.session->info().up, entry.session->front());
      entry.view->setMesh(TriMesh{entry.session->decode(entry.session->meanLatent()), entry.session->meshTemplate().mesh.F});
      entry.view->setCaption(QString("%1  %2").arg(entry.session->displayName(),
                                                   QFileInfo(QString::fromStdString(entry.session->path())).fileName()));
      if (i > 0) entry.view->shareCameraWith(entries_.front()->view);
    }
    entry.view->setObjectName(QString("comparisonView%1").arg(i));
    grid_->addWidget(entry.view, i / columns, i % columns);
  }
}

void ComparisonWindow::reconstructAll() {
  if (entries_.empty() || !input_->mesh()) return;
  std::vector<std::shared_ptr<ModelSession>> sessions;
  for (const auto& entry : entries_) sessions.push_back(entry->session);
  const Vertices input = *input_->mesh();
  const long long generation = ++generation_;
  ++jobs_;
  run_in_background<std::vector<Vertices>>(
      this,
      [sessions, input] {
        std::vector<Vertices> out;
        for (const auto& session : sessions) out.push_back(session->decode(session->encode(input)));
        return out;
      },
      [this, generation](std::vector<Vertices> meshes) {
        --jobs_;
        if (generation == generation_ && meshes.size() == entries_.size()) showReconstructions(meshes);
      },
      [this](const QString& message) {
        --jobs_;
        emit failed(tr("Reconstruction failed"), message);
      });
}

void ComparisonWindow::showReconstructions(const std::vector<Vertices>& meshes) {
  const Vertices& truth = *input_->mesh();
  shared_high_ = 0;
  for (size_t i = 0; i < entries_.size(); ++i) {
    Entry& entry = *entries_[i];
    entry.errors = per_vertex_error(meshes[i], truth);
    entry.stats = summarize(std::vector<double>(entry.errors.data(), entry.errors.data() + entry.errors.size()));
    shared_high_ = std::max(shared_high_, entry.stats.max);
  }
  if (!(shared_high_ > 0)) shared_high_ = 1e-9;
  for (size_t i = 0; i < entries_.size(); ++i) {
    Entry& entry = *entries_[i];
    entry.histogram = histogram_counts(entry.errors, 0.0, shared_high_, kHistogramBins);
    entry.view->setPositions(meshes[i]);
    entry.view->setScalars(entry.errors, 0.0, shared_high_, ColorMap::Viridis, tr("error [%1]").arg(units()));
  }
  entries_.front()->view->frameTightly();  // the shared camera frames every view
  updateStatisticsTable();
  updateHistogramChart();
  emit reconstructed();
}

void ComparisonWindow::updateStatisticsTable() {
  stats_table_->setRowCount(static_cast<int>(entries_.size()));
  int best = -1;
  for (size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i]->stats.count && (best < 0 || entries_[i]->stats.mean < entries_[static_cast<size_t>(best)]->stats.mean))
      best = static_cast<int>(i);
  const QString u = units();
  for (size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = *entries_[i];
    const int row = static_cast<int>(i);
    const bool bold = row == best && entries_.size() > 1;
    stats_table_->setItem(row, 0, cell(QFileInfo(QString::fromStdString(e.session->path())).fileName()));
    stats_table_->setItem(row, 1, cell(e.session->displayName()));
    const double values[] = {e.stats.mean, e.stats.std, e.stats.median, e.stats.max};
    for (int c = 0; c < 4; ++c)
      stats_table_->setItem(row, 2 + c, cell(e.stats.count ? QString("%1 %2").arg(values[c], 0, 'g', 4).arg(u) : "—", bold && c == 0));
  }
}

void ComparisonWindow::updateHistogramChart() {
  QChart* chart = histogram_chart_->chart();
  reset_chart(chart);
  long long highest = 1;
  bool any = false;
  for (size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = *entries_[i];
    if (e.histogram.empty()) continue;
    any = true;
    // A step outline per bundle, so that several histograms stay readable on top of each other.
    auto* series = new QLineSeries;
    series->setName(bundleLabel(static_cast<int>(i)));
    series->setPen(QPen(bundle_color(static_cast<int>(i)), 2));
    const double width = shared_high_ / kHistogramBins;
    for (int b = 0; b < kHistogramBins; ++b) {
      const auto count = static_cast<double>(e.histogram[static_cast<size_t>(b)]);
      series->append(b * width, count);
      series->append((b + 1) * width, count);
      highest = std::max(highest, e.histogram[static_cast<size_t>(b)]);
    }
    chart->addSeries(series);
  }
  if (!any) return;
  auto* x = value_axis(tr("per-vertex error [%1]").arg(units()), 0.0, shared_high_);
  x->setTickCount(6);
  auto* y = value_axis(tr("vertices"), 0.0, static_cast<double>(highest) * 1.05, "%d");
  chart->addAxis(x, Qt::AlignBottom);
  chart->addAxis(y, Qt::AlignLeft);
  for (QAbstractSeries* s : chart->series()) s->attachAxis(x), s->attachAxis(y);
}

void ComparisonWindow::updateCurveChart() {
  QChart* chart = curve_chart_->chart();
  reset_chart(chart);
  double max_epoch = 1, max_loss = 0, max_val = 0;
  for (size_t i = 0; i < entries_.size(); ++i) {
    const auto& curve = entries_[i]->session->info().training_curve;
    if (!curve.is_array()) continue;
    auto* loss = new QLineSeries;
    loss->setName(tr("%1 train loss").arg(bundleLabel(static_cast<int>(i))));
    loss->setPen(QPen(bundle_color(static_cast<int>(i)), 2));
    loss->setPointsVisible(true);
    auto* val = new QLineSeries;
    val->setName(tr("%1 validation error").arg(bundleLabel(static_cast<int>(i))));
    val->setPen(QPen(bundle_color(static_cast<int>(i)), 2, Qt::DashLine));
    val->setPointsVisible(true);
    for (const auto& point : curve) {
      if (!point.is_object() || !point.contains("epoch")) continue;
      const double epoch = point["epoch"].get<double>();
      max_epoch = std::max(max_epoch, epoch);
      if (point.contains("train_loss") && point["train_loss"].is_number()) {
        loss->append(epoch, point["train_loss"].get<double>());
        max_loss = std::max(max_loss, point["train_loss"].get<double>());
      }
      if (point.contains("val_error") && point["val_error"].is_number()) {
        val->append(epoch, point["val_error"].get<double>());
        max_val = std::max(max_val, point["val_error"].get<double>());
      }
    }
    chart->addSeries(loss);
    chart->addSeries(val);
  }
  if (chart->series().isEmpty()) return;
  auto* x = value_axis(tr("epoch"), 0.5, max_epoch + 0.5, "%d");
  x->setTickType(QValueAxis::TicksDynamic);
  x->setTickAnchor(0);
  x->setTickInterval(std::max(1.0, std::round(max_epoch / 10)));
  auto* y_loss = value_axis(tr("training loss"), 0.0, max_loss > 0 ? max_loss * 1.1 : 1.0);
  auto* y_val = value_axis(tr("validation error [%1]").arg(units()), 0.0, max_val > 0 ? max_val * 1.1 : 1.0);
  chart->addAxis(x, Qt::AlignBottom);
  chart->addAxis(y_loss, Qt::AlignLeft);
  chart->addAxis(y_val, Qt::AlignRight);
  const auto series = chart->series();
  for (int k = 0; k < series.size(); ++k) {
    series[k]->attachAxis(x);
    series[k]->attachAxis(k % 2 == 0 ? y_loss : y_val);
  }
}

bool ComparisonWindow::evaluateTestSplit(bool headless) {
  if (entries_.empty() || !dataset_) {
    emit failed(tr("Cannot evaluate"), tr("add bundles and open a dataset (File ▸ Open dataset folder) first"));
    return false;
  }
  std::vector<std::shared_ptr<ModelSession>> sessions;
  for (const auto& entry : entries_) sessions.push_back(entry->session);
  const std::string dir = dataset_->dir();
  const long long samples = dataset_->test().samples();
  const long long total = samples * static_cast<long long>(sessions.size());
  auto progress = std::make_shared<TaskProgress>();
  evaluation_progress_ = progress;
  QPointer<QProgressDialog> dialog;
  if (!headless) {
    dialog = new QProgressDialog(tr("Evaluating %1 bundles on %2 test samples…").arg(sessions.size()).arg(samples),
                                 tr("Cancel"), 0, 1000, this);
    dialog->setWindowTitle(tr("Evaluate on test split"));
    dialog->setWindowModality(Qt::WindowModal);
    dialog->setMinimumDuration(0);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog, &QProgressDialog::canceled, this, &ComparisonWindow::cancelEvaluation);
    // The worker only records; the dialog polls, so progress never floods the event queue.
    auto* poll = new QTimer(dialog);
    connect(poll, &QTimer::timeout, dialog, [dialog, progress, samples, total] {
      const TaskProgress::Snapshot now = progress->snapshot();
      const long long done = std::max(0, now.step) * samples + now.done;  // step: the bundle
      if (dialog && total > 0) dialog->setValue(static_cast<int>(1000 * done / total));
    });
    poll->start(100);
  }
  evaluate_->setEnabled(false);
  ++jobs_;
  const QString u = units();
  run_in_background<std::vector<nlohmann::json>>(
      this,
      [sessions, dir, progress] {
        std::vector<nlohmann::json> results;
        for (size_t i = 0; i < sessions.size(); ++i)
          results.push_back(sessions[i]->evaluateTestSplit(dir, progress->progressFor(static_cast<int>(i))));
        return results;
      },
      [this, sessions, dialog, u, progress](std::vector<nlohmann::json> results) {
        --jobs_;
        evaluate_->setEnabled(true);
        if (dialog) dialog->close();
        if (progress->cancelRequested()) {  // cancelled after the last sample: the user asked to discard it
          table_note_->setText(tr("Evaluation cancelled."));
          emit evaluationCancelled();
          return;
        }
        ErrorTable table(u.toStdString());
        for (size_t i = 0; i < sessions.size(); ++i) {
          const BundleInfo& info = sessions[i]->info();
          std::string row = model_row_name(info.model, info.variant).toStdString();
          const std::string column = "z=" + std::to_string(info.latent);
          if (table.get(row, column)) row += " (" + QFileInfo(QString::fromStdString(sessions[i]->path())).completeBaseName().toStdString() + ")";
          table.set(row, column, error_stats_from_json(results[i], sessions[i]->path()));
        }
        showTable(table);
        emit evaluated();
      },
      [this, dialog](const QString& message) {
        --jobs_;
        evaluate_->setEnabled(true);
        if (dialog) dialog->close();
        if (message == "cancelled") {
          table_note_->setText(tr("Evaluation cancelled."));
          emit evaluationCancelled();
        } else {
          emit failed(tr("Evaluation failed"), message);
        }
      });
  return true;
}

void ComparisonWindow::cancelEvaluation() {
  if (evaluation_progress_) evaluation_progress_->cancel();
}

void ComparisonWindow::showTable(const ErrorTable& table) {
  table_ = table;
  paper_table_->clear();
  paper_table_->setRowCount(static_cast<int>(table.rows().size()));
  paper_table_->setColumnCount(static_cast<int>(table.columns().size()));
  QStringList headers;
  for (const auto& c : table.columns()) headers << QString::fromStdString(c);
  paper_table_->setHorizontalHeaderLabels(headers);
  QStringList rows;
  for (const auto& r : table.rows()) rows << QString::fromStdString(r);
  paper_table_->setVerticalHeaderLabels(rows);
  for (int c = 0; c < static_cast<int>(table.columns().size()); ++c) {
    const int best = table.best_row(c);
    for (int r = 0; r < static_cast<int>(table.rows().size()); ++r) {
      const auto stats = table.get(table.rows()[static_cast<size_t>(r)], table.columns()[static_cast<size_t>(c)]);
      const QString text = stats ? QString("%1 ± %2").arg(stats->mean, 0, 'g', 4).arg(stats->std, 0, 'g', 4) : "";
      paper_table_->setItem(r, c, cell(text, r == best && table.rows().size() > 1));
    }
  }
  table_note_->setText(tr("Average per-vertex error on the %1 test samples of %2 (mean ± std, in %3).")
                           .arg(dataset_ ? dataset_->test().samples() : 0)
                           .arg(dataset_ ? QString::fromStdString(dataset_->dir()) : QString())
                           .arg(QString::fromStdString(table.units())));
  save_table_->setEnabled(true);
  tabs_->setCurrentIndex(1);
}

bool ComparisonWindow::saveTable(const QString& path) {
  if (!table_) return false;
  try {
    write_error_table(path.toStdString(), *table_);
  } catch (const std::exception& e) {
    emit failed(tr("Cannot save the table"), QString::fromStdString(e.what()));
    return false;
  }
  return true;
}

}  // namespace demea::studio
