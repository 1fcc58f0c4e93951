#pragma once
// EditOverlay: the editing marks drawn over a MeshView's ED graph: selected nodes, pinned nodes,
// each handle's target joined to its node, and each handle's residual as a label (dataset units).
// Only drawing: what to draw comes in EditMarkers. The marks live on a renderer layer above the
// mesh (sharing its camera), so a handle or pin behind a finger stays visible, as gizmos do.
#include <Eigen/Core>
#include <QString>
#include <vector>
#include <vtkSmartPointer.h>

#include "demea/geometry/mesh.hpp"

class vtkActor;
class vtkPolyData;
class vtkRenderer;
class vtkTextActor;

namespace demea::studio {

struct HandleMarker {
  int node = 0;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double residual = 0.0;  // |node - target| in the dataset's units
};

struct EditMarkers {
  std::vector<int> selected, pinned;
  std::vector<HandleMarker> handles;
  QString units;
  bool empty() const { return selected.empty() && pinned.empty() && handles.empty(); }
};

class EditOverlay {
 public:
  // `renderer` must already belong to its render window.
  explicit EditOverlay(vtkRenderer* renderer);
  // The scene renderer's camera changed (MeshView::shareCameraWith): follow it.
  void followCamera();
  ~EditOverlay();
  EditOverlay(const EditOverlay&) = delete;
  EditOverlay& operator=(const EditOverlay&) = delete;

  // Redraws the marks for the graph nodes on screen; node_size is the graph's glyph diameter.
  // Marks naming nodes outside `nodes` are skipped.
  void show(const Vertices& nodes, const EditMarkers& markers, double node_size);
  void setVisible(bool on);
  int labelCount() const { return visible_labels_; }
  // Handles beyond this many get no residual label (those with the largest residuals keep theirs).
  static constexpr size_t kMaxResidualLabels = 16;

 private:
  vtkRenderer* scene_;
  vtkSmartPointer<vtkRenderer> renderer_;  // layer 1, over the scene
  vtkSmartPointer<vtkPolyData> selected_, pinned_, targets_, links_;
  vtkSmartPointer<vtkActor> selected_actor_, pinned_actor_, target_actor_, link_actor_;
  std::vector<vtkSmartPointer<vtkTextActor>> labels_;
  int visible_labels_ = 0;
  bool visible_ = true;
};

}  // namespace demea::studio
