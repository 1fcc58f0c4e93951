#include "panels/sample_picker.hpp"

#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>

#include "demea/io/mesh_io.hpp"

namespace demea::studio {

QString test_sample_name(const Dataset& dataset, int index) {
  QString name = QObject::tr("test sample %1").arg(index);
  const auto& labels = dataset.meta().test_labels;
  if (index >= 0 && static_cast<size_t>(index) < labels.size()) {
    const SampleLabel& label = labels[static_cast<size_t>(index)];
    name += QString(" (%1 / %2 / %3)")
                .arg(QString::fromStdString(label.identity), QString::fromStdString(label.sequence))
                .arg(label.frame);
  }
  return name;
}

SamplePicker::SamplePicker(const QString& title, QWidget* parent) : QWidget(parent) {
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(new QLabel(title, this));
  index_ = new QSpinBox(this);
  index_->setObjectName("sampleIndex");
  index_->setToolTip(tr("Test sample of the open dataset"));
  index_->setEnabled(false);
  layout->addWidget(index_);
  auto* file = new QPushButton(tr("Mesh…"), this);
  file->setToolTip(tr("Use a mesh file with the model's topology"));
  layout->addWidget(file);
  label_ = new QLabel(tr("none"), this);
  label_->setMinimumWidth(120);
  label_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(label_, 1);
  connect(index_, &QSpinBox::valueChanged, this, [this](int i) { chooseSample(i); });
  connect(file, &QPushButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Mesh"), QString(),
                                                      tr("Meshes (*.obj *.ply *.off *.stl *.glb *.gltf);;All files (*)"));
    if (!path.isEmpty()) chooseMesh(path);
  });
}

void SamplePicker::setDataset(const Dataset* dataset) {
  dataset_ = dataset;
  const int samples = dataset ? static_cast<int>(dataset->test().samples()) : 0;
  const QSignalBlocker block(index_);
  index_->setRange(0, std::max(0, samples - 1));
  index_->setEnabled(samples > 0);
}

void SamplePicker::setVertexCount(int vertices) {
  vertices_ = vertices;
  if (mesh_ && mesh_->rows() != vertices) {
    mesh_.reset();
    name_.clear();
    label_->setText(tr("none"));
    emit changed();
  }
}

int SamplePicker::sampleIndex() const { return index_->value(); }

bool SamplePicker::chooseVertices(const Vertices& V, const QString& name) {
  if (vertices_ > 0 && V.rows() != vertices_) {
    emit refused(tr("%1 has %2 vertices, the model's template has %3").arg(name).arg(V.rows()).arg(vertices_));
    return false;
  }
  mesh_ = V;
  name_ = name;
  label_->setText(name);
  label_->setToolTip(name);
  emit changed();
  return true;
}

bool SamplePicker::chooseSample(int index) {
  if (!dataset_ || index < 0 || index >= dataset_->test().samples()) {
    emit refused(tr("test sample %1 does not exist (open a dataset first)").arg(index));
    return false;
  }
  if (index_->value() != index) {
    const QSignalBlocker block(index_);
    index_->setValue(index);
  }
  return chooseVertices(dataset_->test().sample_vertices(index), test_sample_name(*dataset_, index));
}

bool SamplePicker::chooseMesh(const QString& path) {
  try {
    return chooseVertices(load_mesh(path.toStdString(), template_vertex_order()).V, QFileInfo(path).fileName());
  } catch (const std::exception& e) {
    emit refused(QString::fromStdString(e.what()));
    return false;
  }
}

}  // namespace demea::studio
