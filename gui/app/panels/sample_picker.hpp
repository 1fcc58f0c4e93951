#pragma once
// SamplePicker: chooses one mesh of the open model's topology, either a test sample of the open
// dataset (by index) or a mesh file. Used for the interpolation endpoints and the transfer target.
#include <QWidget>
#include <optional>

#include "demea/data/dataset.hpp"
#include "demea/geometry/mesh.hpp"

class QLabel;
class QSpinBox;

namespace demea::studio {

class SamplePicker : public QWidget {
  Q_OBJECT
 public:
  explicit SamplePicker(const QString& title, QWidget* parent = nullptr);

  // The dataset whose test split the index refers to (nullptr: files only); not owned.
  void setDataset(const Dataset* dataset);
  // Vertex count every choice must have (the model template's); clears a mismatching choice.
  void setVertexCount(int vertices);
  // Both return false and emit `refused` with the reason when the choice does not fit.
  bool chooseSample(int index);
  bool chooseMesh(const QString& path);
  bool chooseVertices(const Vertices& V, const QString& name);

  const std::optional<Vertices>& mesh() const { return mesh_; }
  const QString& name() const { return name_; }
  int sampleIndex() const;

 signals:
  void changed();
  void refused(const QString& message);

 private:
  const Dataset* dataset_ = nullptr;
  int vertices_ = 0;
  std::optional<Vertices> mesh_;
  QString name_;
  QSpinBox* index_;
  QLabel* label_;
};

// "sample 12 (hand03 / fist / 9012)" for a test sample of `dataset`.
QString test_sample_name(const Dataset& dataset, int index);

}  // namespace demea::studio
