#pragma once
// MeshView: one 3D view of a triangle mesh with the overlays Studio needs: smooth shading,
// wireframe, per-vertex scalar colouring with a scalar bar, the ED graph (node spheres and edge
// lines), a translucent template ghost, camera presets, hover/click picking, and in handle mode
// the editing gestures on ED nodes (click, Shift-click, Ctrl-drag box, dragging the selection in
// the view plane) with the editing marks (views/edit_overlay). The view reports gestures as
// signals; what they mean to the edit is decided elsewhere (editing/).
#include <Eigen/Core>
#include <QString>
#include <memory>
#include <vector>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include "views/color_maps.hpp"
#include "demea/geometry/mesh.hpp"
#include "demea/core/up_direction.hpp"
#include "views/edit_overlay.hpp"
#include "vtk_gl_widget.hpp"

class vtkActor;
class vtkCamera;
class vtkCellPicker;
class vtkPoints;
class vtkPolyData;
class vtkScalarBarActor;
class vtkTextActor;

namespace demea::studio {
class SelectionBox;
}

namespace demea::studio {

enum class CameraPreset { Front, Side, Top, Iso };

class MeshView : public VtkGlWidget {
  Q_OBJECT
 public:
  explicit MeshView(QWidget* parent = nullptr);
  ~MeshView() override;

  // A mesh with new connectivity: replaces what is shown and frames the camera on it.
  void setMesh(const TriMesh& mesh);
  // New positions for the current connectivity (the fast path used while decoding).
  void setPositions(const Vertices& V);
  bool hasMesh() const { return vertex_count_ > 0; }
  int vertexCount() const { return vertex_count_; }
  const Vertices& positions() const { return positions_; }
  const Faces& faces() const { return faces_; }
  void clearMesh();

  // Per-vertex scalars coloured over [low, high] (clamped); title is shown on the scalar bar.
  void setScalars(const Eigen::VectorXd& values, double low, double high, ColorMap map,
                  const QString& title);
  void clearScalars();
  bool hasScalars() const { return has_scalars_; }

  void setWireframe(bool on);
  // ED graph overlay: node positions and undirected edges between node indices.
  void setGraph(const Vertices& nodes, const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& edges);
  void setGraphVisible(bool on);
  bool graphVisible() const { return graph_visible_; }
  void setGhost(const TriMesh& mesh);
  void setGhostVisible(bool on);
  // Caption in the top-left corner (e.g. the model name in a comparison grid).
  void setCaption(const QString& text);
  // Handle mode: left-clicking a graph node selects it (Shift adds), Ctrl+left-drag selects the
  // nodes in a rectangle, and left-dragging a node drags the selection in the view plane instead
  // of turning the camera.
  void setHandleMode(bool on);
  bool handleMode() const { return handle_mode_; }
  const Vertices& graphNodes() const { return graph_nodes_; }
  // The editing marks over the graph (drawn while the graph is visible).
  void setEditMarkers(const EditMarkers& markers);
  const EditMarkers& editMarkers() const { return markers_; }
  // Where node `node` appears in the widget (logical pixels); (-1, -1) when there is none.
  QPoint nodeScreenPosition(int node) const;
  // Graph nodes whose centre projects into `rect` (logical pixels).
  std::vector<int> nodesInRect(const QRect& rect) const;

  // Which way is up in the shown meshes (a model's BundleInfo::up; +Y for plain meshes) and the
  // way they face (detect_front_direction): the camera presets keep up up, and Front looks at
  // the front. Takes effect at the next preset or reset (setMesh resets).
  void setOrientation(UpDirection up, UpDirection front) {
    up_ = up;
    front_ = front;
  }
  UpDirection upDirection() const { return up_; }
  void setCameraPreset(CameraPreset preset);
  void resetCamera();
  // Front view zoomed so the mesh's box fills the viewport (VTK's reset fits the bounding sphere,
  // which leaves a wide row of meshes tiny in a wide, short view).
  void frameTightly();
  vtkCamera* camera() const;
  // Shares `other`'s camera: both views then always show the same viewpoint.
  void shareCameraWith(MeshView* other);

  // Renders the current frame and writes it as PNG through a temporary (the previous file stays
  // whole on a full disk); false if it could not be written, with the file and the reason in `error`.
  bool saveScreenshot(const QString& path, QString* error = nullptr);
  vtkRenderer* renderer() const { return renderer_; }

  // Vertex under a widget position (logical pixels), or -1.
  int pickVertex(const QPoint& position);

 signals:
  void vertexHovered(int vertex);   // -1 when the cursor leaves the mesh
  void vertexClicked(int vertex);
  // Handle mode gestures. nodePressed comes first for every press on a node; a drag that follows
  // reports offsets of the pressed node in the view plane at its depth at mouse-down.
  void nodePressed(int node, bool additive);
  void nodesBoxSelected(const std::vector<int>& nodes, bool additive);
  void emptySpaceClicked(bool additive);
  void selectionDragStarted(int node);
  void selectionDragMoved(const Eigen::Vector3d& offset);
  void selectionDragFinished();

 protected:
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;

 private:
  int nodeNear(const QPoint& position, double max_pixels) const;
  Eigen::Vector3d worldAtDepthOf(const Eigen::Vector3d& anchor, const QPoint& position) const;
  void updateNormals();
  void updateGraphGlyphScale();
  void updateOverlay();
  double graphGlyphSize() const;

  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkPolyData> surface_, graph_, ghost_;
  vtkSmartPointer<vtkActor> surface_actor_, wire_actor_, node_actor_, edge_actor_, ghost_actor_;
  vtkSmartPointer<vtkScalarBarActor> scalar_bar_;
  vtkSmartPointer<vtkTextActor> caption_;
  vtkSmartPointer<vtkCellPicker> picker_;
  Vertices positions_;
  UpDirection up_, front_{2, 1};
  Faces faces_;
  Vertices graph_nodes_;
  int vertex_count_ = 0;
  bool has_scalars_ = false, graph_visible_ = false, ghost_visible_ = false, wireframe_ = false;
  bool handle_mode_ = false;
  int pressed_node_ = -1;  // handle mode: the node under the press, while the button is down
  bool dragging_selection_ = false;
  Eigen::Vector3d drag_anchor_ = Eigen::Vector3d::Zero();
  std::unique_ptr<EditOverlay> overlay_;
  std::unique_ptr<SelectionBox> selection_box_;  // shown while a Ctrl-drag box selection is open
  EditMarkers markers_;
  QPoint press_position_;
  unsigned long camera_observer_ = 0;
};

}  // namespace demea::studio
