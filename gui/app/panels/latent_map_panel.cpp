#include "panels/latent_map_panel.hpp"

#include <QApplication>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <algorithm>

#include "views/color_maps.hpp"
#include "model_session.hpp"
#include "sequence_export.hpp"
#include "views/latent_map_view.hpp"
#include "views/mesh_thumbnail.hpp"

namespace demea::studio {

namespace {

// Tableau's ten categorical colours, repeated for more categories.
constexpr QRgb kCategoryColors[] = {0x4e79a7, 0xf28e2b, 0xe15759, 0x76b7b2, 0x59a14f,
                                    0xedc948, 0xb07aa1, 0xff9da7, 0x9c755f, 0xbab0ac};
constexpr int kColorCount = sizeof(kCategoryColors) / sizeof(kCategoryColors[0]);
constexpr double kErrorPercentile = 0.98;  // the colour ramp ends here, so outliers do not wash it out

QColor category_color(int i) { return QColor::fromRgb(kCategoryColors[i % kColorCount]); }

}  // namespace

LatentMapPanel::LatentMapPanel(QWidget* parent)
    : QWidget(parent), job_(new LatentMapJob(this)), thumbnail_runner_(std::make_unique<LatestJobRunner>()) {
  auto* layout = new QVBoxLayout(this);
  auto* top = new QHBoxLayout;
  compute_ = new QPushButton(tr("Compute map"), this);
  compute_->setObjectName("computeLatentMap");
  compute_->setToolTip(tr("Encode the open dataset's training and test samples and project their latents by PCA"));
  max_samples_ = new QSpinBox(this);
  max_samples_->setRange(2, 1000000);
  max_samples_->setValue(20000);
  max_samples_->setPrefix(tr("at most "));
  max_samples_->setToolTip(tr("Samples to encode, chosen evenly from both splits"));
  coloring_box_ = new QComboBox(this);
  coloring_box_->addItems({tr("Colour by identity"), tr("Colour by clip"), tr("Colour by split"), tr("Colour by error")});
  top->addWidget(compute_);
  top->addWidget(max_samples_);
  top->addWidget(coloring_box_, 1);
  layout->addLayout(top);
  auto* progress_row = new QHBoxLayout;
  progress_ = new QProgressBar(this);
  cancel_ = new QPushButton(tr("Cancel"), this);
  progress_row->addWidget(progress_, 1);
  progress_row->addWidget(cancel_);
  layout->addLayout(progress_row);
  progress_->hide();
  cancel_->hide();
  view_ = new LatentMapView(this);
  view_->setObjectName("latentMapView");
  layout->addWidget(view_, 1);
  summary_ = new QLabel(tr("Open a model and its dataset, then Compute map."), this);
  summary_->setWordWrap(true);
  layout->addWidget(summary_);
  auto* path_row = new QHBoxLayout;
  path_mode_ = new QPushButton(tr("Draw path"), this);
  path_mode_->setCheckable(true);
  path_mode_->setToolTip(tr("Drag on the map to draw a path (Shift+drag draws one at any time)"));
  path_frames_ = new QSpinBox(this);
  path_frames_->setRange(2, 10000);
  path_frames_->setValue(60);
  path_frames_->setSuffix(tr(" frames"));
  export_path_ = new QPushButton(tr("Export path…"), this);
  export_path_->setObjectName("exportLatentPath");
  path_row->addWidget(path_mode_);
  path_row->addWidget(path_frames_);
  path_row->addWidget(export_path_, 1);
  layout->addLayout(path_row);
  neighbour_list_ = new QTreeWidget(this);
  neighbour_list_->setObjectName("latentNeighbours");
  neighbour_list_->setHeaderLabels({tr("Nearest samples"), tr("Distance")});
  neighbour_list_->setRootIsDecorated(false);
  neighbour_list_->setMaximumHeight(150);
  neighbour_list_->header()->setSectionResizeMode(0, QHeaderView::Stretch);
  layout->addWidget(neighbour_list_);

  connect(compute_, &QPushButton::clicked, this, &LatentMapPanel::computeMap);
  connect(cancel_, &QPushButton::clicked, this, &LatentMapPanel::cancel);
  connect(coloring_box_, &QComboBox::currentIndexChanged, this, [this](int i) { setColoring(static_cast<Coloring>(i)); });
  connect(path_mode_, &QPushButton::toggled, view_, &LatentMapView::setPathMode);
  connect(view_, &LatentMapView::hovered, this, &LatentMapPanel::onHovered);
  connect(view_, &LatentMapView::sampleClicked, this, [this](int index) {
    if (hasMap() && index >= 0) emit latentRequested(data_.map->latent(index));
  });
  connect(view_, &LatentMapView::cursorPressed, this, &LatentMapPanel::gestureStarted);
  connect(view_, &LatentMapView::cursorReleased, this, &LatentMapPanel::gestureFinished);
  connect(view_, &LatentMapView::cursorMoved, this, [this](const QPointF& p) {
    if (hasMap()) emit latentRequested(data_.map->unproject({p.x(), p.y()}));
  });
  connect(view_, &LatentMapView::pathDrawn, this, [this] {
    path_mode_->setChecked(false);
    updatePathControls();
  });
  connect(neighbour_list_, &QTreeWidget::itemActivated, this, [this](QTreeWidgetItem* item) {
    const int index = item->data(0, Qt::UserRole).toInt();
    if (hasMap() && index >= 0 && index < data_.map->size()) emit latentRequested(data_.map->latent(index));
  });
  attach_sequence_export_menu(export_path_, "latent-path", [this](const QString& target) { emit pathExportRequested(target); });
  connect(job_, &LatentMapJob::progressed, this, [this](long long done, long long total) {
    progress_->setRange(0, static_cast<int>(std::max(1LL, total)));
    progress_->setValue(static_cast<int>(done));
    progress_->setFormat(tr("encoding %v / %m samples"));
  });
  connect(job_, &LatentMapJob::finished, this, [this](const LatentMapData& data) {
    finishJob();
    if (job_session_ != session_) return;  // the model changed meanwhile: these latents are not its
    setData(data, data_dir_);
    summary_->setText(summary_->text() + tr(" Encoded in %1 s.").arg(job_clock_.elapsed() / 1000.0, 0, 'f', 1));
  });
  connect(job_, &LatentMapJob::failed, this, [this](const QString& message) {
    finishJob();
    emit failed(tr("Cannot compute the latent map"), message);
  });
  connect(job_, &LatentMapJob::cancelled, this, [this] {
    finishJob();
    summary_->setText(tr("Latent map cancelled."));
  });
  updatePathControls();
}

LatentMapPanel::~LatentMapPanel() { thumbnail_runner_.reset(); }

void LatentMapPanel::setSession(std::shared_ptr<const ModelSession> session) {
  job_->cancel();
  session_ = std::move(session);
  setData({});
  summary_->setText(session_ ? tr("Open the model's dataset (Test set dock), then Compute map.")
                             : tr("Open a model and its dataset, then Compute map."));
}

void LatentMapPanel::setDataset(const Dataset* dataset) {
  dataset_ = dataset;
  thumbnails_.clear();
}

bool LatentMapPanel::computeMap() {
  const QString title = tr("Cannot compute the latent map");
  if (!session_) {
    emit failed(title, tr("open a model bundle first"));
    return false;
  }
  if (!dataset_) {
    emit failed(title, tr("open the model's dataset folder first (File ▸ Open dataset folder)"));
    return false;
  }
  if (job_->running()) {
    emit failed(title, tr("a latent map is still being computed; wait for it or cancel it"));
    return false;
  }
  data_dir_ = QString::fromStdString(dataset_->dir());
  job_session_ = session_;
  job_clock_.start();
  if (!job_->start(session_, data_dir_, max_samples_->value())) return false;
  compute_->setEnabled(false);
  progress_->setValue(0);
  progress_->show();
  cancel_->show();
  summary_->setText(tr("Encoding the samples of %1…").arg(data_dir_));
  return true;
}

void LatentMapPanel::cancel() { job_->cancel(); }

bool LatentMapPanel::busy() const { return job_->running(); }

void LatentMapPanel::finishJob() {
  compute_->setEnabled(true);
  progress_->hide();
  cancel_->hide();
}

void LatentMapPanel::setData(LatentMapData data, const QString& dataset_dir) {
  data_ = std::move(data);
  data_dir_ = dataset_dir;
  thumbnails_.clear();
  hover_text_.clear();
  view_->setMap(data_.map);
  if (data_.map) {
    const Eigen::Vector2d explained = data_.map->explained_variance() * 100;
    view_->setAxisTitles(tr("PC1 (%1 % of the variance)").arg(explained(0), 0, 'f', 1),
                         tr("PC2 (%1 % of the variance)").arg(explained(1), 0, 'f', 1));
    const auto tests = std::count_if(data_.samples.begin(), data_.samples.end(), [](const LatentMapSample& s) { return s.test; });
    summary_->setText(tr("%1 samples (%2 training, %3 test), PCA of %4-dimensional latents. Hover: label; click: "
                         "decode; drag: decode under the cursor; Shift+drag: draw a path; wheel: zoom.")
                          .arg(data_.map->size()).arg(static_cast<long long>(data_.samples.size()) - tests).arg(tests)
                          .arg(data_.map->dimensions()));
  } else {
    view_->setAxisTitles({}, {});
    view_->setLegend({}, {});
  }
  recolor();
  setCurrentLatent(current_latent_);
  updatePathControls();
  if (data_.map) emit mapReady();
}

void LatentMapPanel::setColoring(Coloring coloring) {
  coloring_ = coloring;
  if (coloring_box_->currentIndex() != static_cast<int>(coloring)) coloring_box_->setCurrentIndex(static_cast<int>(coloring));
  recolor();
}

void LatentMapPanel::recolor() {
  if (!hasMap()) return;
  std::vector<QRgb> colors(data_.samples.size());
  std::vector<LatentMapView::LegendEntry> legend;
  if (coloring_ == Coloring::Error) {
    std::vector<double> errors;
    for (const LatentMapSample& s : data_.samples) errors.push_back(s.error);
    std::sort(errors.begin(), errors.end());
    const double low = errors.front();
    const double high = std::max(low + 1e-12, errors[static_cast<size_t>(kErrorPercentile * static_cast<double>(errors.size() - 1))]);
    for (size_t i = 0; i < colors.size(); ++i)
      colors[i] = color_map_sample(ColorMap::Viridis, (data_.samples[i].error - low) / (high - low)).rgb();
    for (int stop = 0; stop <= 4; ++stop) legend.push_back({QString(), color_map_sample(ColorMap::Viridis, stop / 4.0)});
    legend.front().name = QString::number(low, 'g', 3);
    legend.back().name = tr("≥ %1").arg(high, 0, 'g', 3);
    view_->setColors(std::move(colors));
    view_->setLegend(tr("Error (%1)").arg(data_.units), std::move(legend), true);
    return;
  }
  if (coloring_ == Coloring::Split) {
    for (size_t i = 0; i < colors.size(); ++i) colors[i] = category_color(data_.samples[i].test ? 1 : 0).rgb();
    legend = {{tr("training"), category_color(0)}, {tr("test"), category_color(1)}};
  } else {
    const QStringList& names = coloring_ == Coloring::Identity ? data_.identities : data_.clips;
    for (size_t i = 0; i < colors.size(); ++i) {
      const LatentMapSample& s = data_.samples[i];
      colors[i] = category_color(coloring_ == Coloring::Identity ? s.identity : s.clip).rgb();
    }
    for (int i = 0; i < names.size(); ++i) legend.push_back({names[i], category_color(i)});
  }
  view_->setColors(std::move(colors));
  const QString titles[] = {tr("Identity"), tr("Clip"), tr("Split")};
  view_->setLegend(titles[static_cast<int>(coloring_)], std::move(legend));
}

void LatentMapPanel::setCurrentLatent(const std::vector<float>& latent) {
  current_latent_ = latent;
  if (hasMap() && static_cast<int>(latent.size()) == data_.map->dimensions()) {
    current_ = data_.map->project(latent);
    neighbours_ = data_.map->nearest_latents(latent, kNeighbours);
  } else {
    current_.reset();
    neighbours_.clear();
  }
  view_->setCurrent(current_);
  updateNeighbours();
}

void LatentMapPanel::updateNeighbours() {
  neighbour_list_->clear();
  for (const LatentNeighbour& n : neighbours_) {
    auto* item = new QTreeWidgetItem(neighbour_list_, {data_.label(n.index), QString::number(n.distance, 'g', 4)});
    item->setData(0, Qt::UserRole, n.index);
    item->setTextAlignment(1, Qt::AlignRight);
  }
}

void LatentMapPanel::onHovered(int index) {
  hover_text_ = data_.label(index);
  if (index < 0) return;
  const auto cached = thumbnails_.constFind(index);
  view_->setHoverCard(index, hover_text_, cached != thumbnails_.constEnd() ? *cached : QImage());
  // Thumbnails show the dataset's own sample, so only while the map's dataset is the one open.
  if (cached != thumbnails_.constEnd() || !dataset_ || QString::fromStdString(dataset_->dir()) != data_dir_) return;
  const LatentMapSample& sample = data_.samples[static_cast<size_t>(index)];
  const NpyArray& split = sample.test ? dataset_->test() : dataset_->train();
  if (sample.index >= split.samples()) return;
  const Vertices vertices = split.sample_vertices(sample.index);
  const Faces faces = dataset_->template_mesh().F;
  QPointer<LatentMapPanel> guard(this);
  thumbnail_runner_->submit([guard, index, vertices, faces](const std::atomic<bool>& cancelled) {
    if (cancelled) return;
    const QImage image = render_mesh_thumbnail(vertices, faces, kThumbnailPixels);
    QMetaObject::invokeMethod(qApp, [guard, index, image] {
      if (guard) guard->showThumbnail(index, image);
    });
  });
}

void LatentMapPanel::showThumbnail(int index, const QImage& image) {
  if (thumbnails_.size() >= kCachedThumbnails) thumbnails_.clear();  // bounded: about 19 MB at most
  thumbnails_.insert(index, image);
  if (view_->hoveredIndex() == index) view_->setHoverCard(index, data_.label(index), image);
}

void LatentMapPanel::setPath(const std::vector<Eigen::Vector2d>& path) {
  view_->setPath(path);
  updatePathControls();
}

int LatentMapPanel::pathFrames() const { return path_frames_->value(); }
void LatentMapPanel::setPathFrames(int frames) { path_frames_->setValue(frames); }

std::vector<Latent> LatentMapPanel::pathLatents() const {
  if (!hasMap() || view_->path().size() < 2) return {};
  std::vector<Latent> latents;
  for (const Eigen::Vector2d& p : resample_path(view_->path(), pathFrames())) latents.push_back(data_.map->unproject(p));
  return latents;
}

void LatentMapPanel::updatePathControls() {
  export_path_->setEnabled(hasMap() && view_->path().size() >= 2);
  path_mode_->setEnabled(hasMap());
}

}  // namespace demea::studio
