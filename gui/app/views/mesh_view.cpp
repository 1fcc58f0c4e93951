#include "views/mesh_view.hpp"

#include <Eigen/Geometry>
#include <QBuffer>
#include <QMouseEvent>
#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellPicker.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkGlyph3DMapper.h>
#include <vtkIdTypeArray.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkLookupTable.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <ostream>

#include "demea/io/atomic_file.hpp"
#include "views/selection_box.hpp"

namespace demea::studio {

namespace {

// Trackball camera without VTK's single-letter shortcuts ('w', 's', 'e', 'q', '3', ...), which
// would fight Studio's own actions; 'r' still resets the camera.
class StudioInteractorStyle : public vtkInteractorStyleTrackballCamera {
 public:
  static StudioInteractorStyle* New();
  vtkTypeMacro(StudioInteractorStyle, vtkInteractorStyleTrackballCamera)
  void OnChar() override {
    if (Interactor && (Interactor->GetKeyCode() == 'r' || Interactor->GetKeyCode() == 'R'))
      vtkInteractorStyleTrackballCamera::OnChar();
  }
};
vtkStandardNewMacro(StudioInteractorStyle);

vtkSmartPointer<vtkPoints> to_points(const Vertices& V) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(V.rows());
  std::copy(V.data(), V.data() + V.size(), static_cast<double*>(points->GetVoidPointer(0)));
  return points;
}

vtkSmartPointer<vtkCellArray> to_triangles(const Faces& F) {
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->AllocateExact(F.rows(), F.rows() * 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const vtkIdType ids[3] = {F(f, 0), F(f, 1), F(f, 2)};
    cells->InsertNextCell(3, ids);
  }
  return cells;
}

// The engine's smooth normals as a VTK array.
vtkSmartPointer<vtkFloatArray> vtk_vertex_normals(const Vertices& V, const Faces& F) {
  const Vertices N = demea::vertex_normals(V, F);
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(N.rows());
  float* out = normals->GetPointer(0);
  for (Eigen::Index i = 0; i < N.size(); ++i) out[i] = static_cast<float>(N.data()[i]);
  return normals;
}

}  // namespace

MeshView::MeshView(QWidget* parent) : VtkGlWidget(parent) {
  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetBackground(0.93, 0.94, 0.96);
  renderer_->SetBackground2(0.72, 0.76, 0.82);
  renderer_->GradientBackgroundOn();
  renderer_->UseFXAAOff();
  renderWindow()->AddRenderer(renderer_);
  vtkNew<StudioInteractorStyle> style;
  interactor()->SetInteractorStyle(style);

  surface_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPolyDataMapper> surface_mapper;
  surface_mapper->SetInputData(surface_);
  surface_mapper->ScalarVisibilityOff();
  surface_mapper->SetResolveCoincidentTopologyToPolygonOffset();
  surface_actor_ = vtkSmartPointer<vtkActor>::New();
  surface_actor_->SetMapper(surface_mapper);
  surface_actor_->GetProperty()->SetColor(0.80, 0.72, 0.62);
  surface_actor_->GetProperty()->SetSpecular(0.15);
  surface_actor_->GetProperty()->SetSpecularPower(20);
  surface_actor_->GetProperty()->SetInterpolationToPhong();

  vtkNew<vtkPolyDataMapper> wire_mapper;
  wire_mapper->SetInputData(surface_);
  wire_mapper->ScalarVisibilityOff();
  wire_actor_ = vtkSmartPointer<vtkActor>::New();
  wire_actor_->SetMapper(wire_mapper);
  wire_actor_->GetProperty()->SetRepresentationToWireframe();
  wire_actor_->GetProperty()->SetColor(0.15, 0.18, 0.22);
  wire_actor_->GetProperty()->SetOpacity(0.6);
  wire_actor_->GetProperty()->LightingOff();
  wire_actor_->VisibilityOff();

  graph_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(10);
  sphere->SetPhiResolution(8);
  vtkNew<vtkGlyph3DMapper> node_mapper;
  node_mapper->SetInputData(graph_);
  node_mapper->SetSourceConnection(sphere->GetOutputPort());
  node_mapper->ScalingOn();  // ScaleFactor (updateGraphGlyphScale) applies only with scaling on
  node_mapper->SetScaleModeToNoDataScaling();
  node_mapper->ScalarVisibilityOff();
  node_actor_ = vtkSmartPointer<vtkActor>::New();
  node_actor_->SetMapper(node_mapper);
  node_actor_->GetProperty()->SetColor(0.85, 0.20, 0.15);
  node_actor_->VisibilityOff();
  vtkNew<vtkPolyDataMapper> edge_mapper;
  edge_mapper->SetInputData(graph_);
  edge_mapper->ScalarVisibilityOff();
  edge_actor_ = vtkSmartPointer<vtkActor>::New();
  edge_actor_->SetMapper(edge_mapper);
  edge_actor_->GetProperty()->SetColor(0.20, 0.25, 0.60);
  edge_actor_->GetProperty()->SetLineWidth(1.5);
  edge_actor_->GetProperty()->LightingOff();
  edge_actor_->VisibilityOff();

  ghost_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPolyDataMapper> ghost_mapper;
  ghost_mapper->SetInputData(ghost_);
  ghost_actor_ = vtkSmartPointer<vtkActor>::New();
  ghost_actor_->SetMapper(ghost_mapper);
  ghost_actor_->GetProperty()->SetColor(0.35, 0.55, 0.85);
  ghost_actor_->GetProperty()->SetOpacity(0.18);
  ghost_actor_->VisibilityOff();

  scalar_bar_ = vtkSmartPointer<vtkScalarBarActor>::New();
  scalar_bar_->SetNumberOfLabels(5);
  scalar_bar_->SetLabelFormat("%.3g");
  scalar_bar_->SetMaximumWidthInPixels(90);
  scalar_bar_->SetBarRatio(0.25);
  scalar_bar_->SetPosition(0.86, 0.08);
  scalar_bar_->SetWidth(0.12);
  scalar_bar_->SetHeight(0.8);
  scalar_bar_->UnconstrainedFontSizeOn();
  for (vtkTextProperty* text : {scalar_bar_->GetLabelTextProperty(), scalar_bar_->GetTitleTextProperty()}) {
    text->SetColor(0.1, 0.1, 0.12);
    text->ShadowOff();
    text->ItalicOff();
    text->SetFontSize(13);
  }
  scalar_bar_->VisibilityOff();

  caption_ = vtkSmartPointer<vtkTextActor>::New();
  caption_->GetTextProperty()->SetColor(0.1, 0.1, 0.12);
  caption_->GetTextProperty()->SetFontSize(15);
  caption_->GetTextProperty()->BoldOn();
  caption_->GetTextProperty()->SetVerticalJustificationToTop();
  caption_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  caption_->SetPosition(0.02, 0.97);
  caption_->VisibilityOff();

  for (vtkActor* actor : {surface_actor_.Get(), wire_actor_.Get(), node_actor_.Get(), edge_actor_.Get(),
                          ghost_actor_.Get()})
    renderer_->AddActor(actor);
  renderer_->AddActor2D(scalar_bar_);
  renderer_->AddActor2D(caption_);

  overlay_ = std::make_unique<EditOverlay>(renderer_);
  selection_box_ = std::make_unique<SelectionBox>(renderer_);

  picker_ = vtkSmartPointer<vtkCellPicker>::New();
  picker_->SetTolerance(0.0005);
  picker_->PickFromListOn();
  picker_->AddPickList(surface_actor_);

  shareCameraWith(nullptr);
}

MeshView::~MeshView() {
  selection_box_.reset();
  overlay_.reset();
  if (camera_observer_) renderer_->GetActiveCamera()->RemoveObserver(camera_observer_);
}

void MeshView::setMesh(const TriMesh& mesh) {
  positions_ = mesh.V;
  faces_ = mesh.F;
  vertex_count_ = mesh.num_vertices();
  surface_->SetPoints(to_points(mesh.V));
  surface_->SetPolys(to_triangles(mesh.F));
  updateNormals();
  surface_->Modified();
  updateGraphGlyphScale();
  resetCamera();
  // A new mesh is shown once as a quick frame too, so that the first slider drag does not pay
  // for the quick frames' buffers and shaders (measured: an 90 ms stall on the first move).
  requestQuickFrame();
}

void MeshView::clearMesh() {
  setMesh(TriMesh{});
  vertex_count_ = 0;
  clearScalars();
  setGraphVisible(false);
  setGhostVisible(false);
}

void MeshView::setPositions(const Vertices& V) {
  if (V.rows() != vertex_count_) {
    setMesh(TriMesh{V, faces_});
    return;
  }
  positions_ = V;
  vtkPoints* points = surface_->GetPoints();
  std::copy(V.data(), V.data() + V.size(), static_cast<double*>(points->GetVoidPointer(0)));
  points->Modified();
  updateNormals();
  surface_->Modified();
  renderer_->ResetCameraClippingRange();
  requestQuickFrame();
}

void MeshView::updateNormals() {
  surface_->GetPointData()->SetNormals(vtk_vertex_normals(positions_, faces_));
}

void MeshView::setScalars(const Eigen::VectorXd& values, double low, double high, ColorMap map,
                          const QString& title) {
  if (values.size() != vertex_count_) return;
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName("scalars");
  array->SetNumberOfTuples(values.size());
  std::copy(values.data(), values.data() + values.size(), array->GetPointer(0));
  surface_->GetPointData()->SetScalars(array);
  auto table = make_lookup_table(map, low, high);
  auto* mapper = vtkPolyDataMapper::SafeDownCast(surface_actor_->GetMapper());
  mapper->SetLookupTable(table);
  mapper->UseLookupTableScalarRangeOn();
  mapper->SetScalarModeToUsePointData();
  mapper->ScalarVisibilityOn();
  surface_actor_->GetProperty()->SetSpecular(0.05);
  scalar_bar_->SetLookupTable(table);
  const QByteArray utf8 = title.toUtf8();
  scalar_bar_->SetTitle(utf8.constData());
  scalar_bar_->VisibilityOn();
  has_scalars_ = true;
  requestRender();
}

void MeshView::clearScalars() {
  surface_->GetPointData()->SetScalars(nullptr);
  vtkPolyDataMapper::SafeDownCast(surface_actor_->GetMapper())->ScalarVisibilityOff();
  surface_actor_->GetProperty()->SetSpecular(0.15);
  scalar_bar_->VisibilityOff();
  has_scalars_ = false;
  requestRender();
}

void MeshView::setWireframe(bool on) {
  wireframe_ = on;
  wire_actor_->SetVisibility(on);
  requestRender();
}

void MeshView::setGraph(const Vertices& nodes,
                        const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& edges) {
  graph_nodes_ = nodes;
  graph_->SetPoints(to_points(nodes));
  vtkNew<vtkCellArray> lines;
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const vtkIdType ids[2] = {edges(e, 0), edges(e, 1)};
    lines->InsertNextCell(2, ids);
  }
  graph_->SetLines(lines);
  graph_->Modified();
  updateGraphGlyphScale();
  updateOverlay();
  requestRender();
}

double MeshView::graphGlyphSize() const {
  if (!vertex_count_) return 0.0;
  double bounds[6];
  surface_->GetBounds(bounds);
  const double diagonal = std::sqrt(std::pow(bounds[1] - bounds[0], 2) + std::pow(bounds[3] - bounds[2], 2) +
                                    std::pow(bounds[5] - bounds[4], 2));
  return diagonal * 0.008;
}

void MeshView::updateGraphGlyphScale() {
  if (!vertex_count_) return;
  auto* mapper = vtkGlyph3DMapper::SafeDownCast(node_actor_->GetMapper());
  mapper->SetScaleFactor(graphGlyphSize());
}

void MeshView::setGraphVisible(bool on) {
  graph_visible_ = on && graph_nodes_.rows() > 0;
  node_actor_->SetVisibility(graph_visible_);
  edge_actor_->SetVisibility(graph_visible_);
  updateOverlay();
  requestRender();
}

void MeshView::setEditMarkers(const EditMarkers& markers) {
  markers_ = markers;
  updateOverlay();
  requestRender();
}

void MeshView::updateOverlay() {
  overlay_->setVisible(graph_visible_);
  if (graph_visible_) overlay_->show(graph_nodes_, markers_, graphGlyphSize());
}

QPoint MeshView::nodeScreenPosition(int node) const {
  if (node < 0 || node >= graph_nodes_.rows()) return {-1, -1};
  renderer_->SetWorldPoint(graph_nodes_(node, 0), graph_nodes_(node, 1), graph_nodes_(node, 2), 1.0);
  renderer_->WorldToDisplay();
  const double* d = renderer_->GetDisplayPoint();
  const double ratio = renderPixelRatio();
  const int* size = renderWindow()->GetSize();
  return QPoint(static_cast<int>(std::lround(d[0] / ratio)), static_cast<int>(std::lround((size[1] - 1 - d[1]) / ratio)));
}

std::vector<int> MeshView::nodesInRect(const QRect& rect) const {
  std::vector<int> inside;
  const QRect box = rect.normalized();
  for (int l = 0; l < graph_nodes_.rows(); ++l)
    if (box.contains(nodeScreenPosition(l))) inside.push_back(l);
  return inside;
}

void MeshView::setGhost(const TriMesh& mesh) {
  ghost_->SetPoints(to_points(mesh.V));
  ghost_->SetPolys(to_triangles(mesh.F));
  ghost_->GetPointData()->SetNormals(vtk_vertex_normals(mesh.V, mesh.F));
  ghost_->Modified();
  requestRender();
}

void MeshView::setGhostVisible(bool on) {
  ghost_visible_ = on && ghost_->GetNumberOfPoints() > 0;
  ghost_actor_->SetVisibility(ghost_visible_);
  requestRender();
}

void MeshView::setCaption(const QString& text) {
  const QByteArray utf8 = text.toUtf8();
  caption_->SetInput(utf8.constData());
  caption_->SetVisibility(!text.isEmpty());
  requestRender();
}

void MeshView::setHandleMode(bool on) {
  handle_mode_ = on;
  if (on) setGraphVisible(true);
}

vtkCamera* MeshView::camera() const { return renderer_->GetActiveCamera(); }

void MeshView::shareCameraWith(MeshView* other) {
  if (camera_observer_) renderer_->GetActiveCamera()->RemoveObserver(camera_observer_);
  if (other) renderer_->SetActiveCamera(other->camera());
  if (overlay_) overlay_->followCamera();
  vtkNew<vtkCallbackCommand> repaint;
  repaint->SetClientData(this);
  repaint->SetCallback([](vtkObject*, unsigned long, void* client, void*) {
    static_cast<MeshView*>(client)->requestRender();
  });
  camera_observer_ = renderer_->GetActiveCamera()->AddObserver(vtkCommand::ModifiedEvent, repaint);
  requestRender();
}

namespace {

struct ViewAxes {
  Eigen::Vector3d up, front, side;  // side = up x front: the character's left, +X for glTF's frame
};

Eigen::Vector3d unit(UpDirection direction) { return Eigen::Vector3d::Unit(direction.axis) * direction.sign; }

ViewAxes view_axes(UpDirection up, UpDirection front) {
  ViewAxes axes;
  axes.up = unit(up);
  axes.front = front.axis == up.axis ? unit(UpDirection{(up.axis + 1) % 3, 1}) : unit(front);
  axes.side = axes.up.cross(axes.front);
  return axes;
}

}  // namespace

void MeshView::setCameraPreset(CameraPreset preset) {
  vtkCamera* cam = camera();
  cam->SetFocalPoint(0, 0, 0);
  const ViewAxes axes = view_axes(up_, front_);
  const auto place = [cam](const Eigen::Vector3d& position, const Eigen::Vector3d& view_up) {
    cam->SetPosition(position.x(), position.y(), position.z());
    cam->SetViewUp(view_up.x(), view_up.y(), view_up.z());
  };
  switch (preset) {
    case CameraPreset::Front: place(axes.front, axes.up); break;
    case CameraPreset::Side: place(axes.side, axes.up); break;
    case CameraPreset::Top: place(axes.up, -axes.front); break;
    case CameraPreset::Iso: place(axes.side + 0.8 * axes.up + axes.front, axes.up); break;
  }
  renderer_->ResetCamera();
  cam->Zoom(1.15);
  renderer_->ResetCameraClippingRange();
  requestRender();
}

void MeshView::resetCamera() { setCameraPreset(CameraPreset::Front); }

void MeshView::frameTightly() {
  resetCamera();
  if (!vertex_count_ || width() <= 0 || height() <= 0) return;
  const Eigen::Vector3d extent = (positions_.colwise().maxCoeff() - positions_.colwise().minCoeff()).transpose();
  const ViewAxes axes = view_axes(up_, front_);
  const double tall = extent.dot(axes.up.cwiseAbs()), wide = extent.dot(axes.side.cwiseAbs());
  if (!(tall > 0) || !(wide > 0)) return;
  vtkCamera* cam = camera();
  // The front view: the box's extents across and up against the visible plane.
  const double visible_height = 2 * cam->GetDistance() * std::tan(0.5 * cam->GetViewAngle() * M_PI / 180);
  const double aspect = static_cast<double>(width()) / height(), margin = 1.25;  // room for the caption
  cam->Zoom(std::min(visible_height / (margin * tall), visible_height * aspect / (margin * wide)));
  renderer_->ResetCameraClippingRange();
  requestRender();
}

bool MeshView::saveScreenshot(const QString& path, QString* error) {
  const QImage image = grabFullResolution();
  // Encoded in memory, then written through a temporary: Qt's PNG writer jumps out of a failed
  // write past its own destructors (an image leaked per screenshot to a full disk, found by
  // --monkey under LeakSanitizer), and saving straight to the path truncated the previous file.
  QByteArray png;
  QBuffer buffer(&png);
  if (image.isNull() || !buffer.open(QIODevice::WriteOnly) || !image.save(&buffer, "PNG")) {
    if (error) *error = tr("%1: the view could not be captured as a PNG image").arg(path);
    return false;
  }
  try {
    write_file_atomically(path.toStdString(), [&png](std::ostream& out) { out.write(png.constData(), png.size()); });
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return false;
  }
  return true;
}

int MeshView::pickVertex(const QPoint& position) {
  if (!vertex_count_) return -1;
  const double ratio = renderPixelRatio();
  const int* size = renderWindow()->GetSize();
  const double x = position.x() * ratio, y = size[1] - 1 - position.y() * ratio;
  if (!picker_->Pick(x, y, 0, renderer_) || picker_->GetCellId() < 0) return -1;
  const Eigen::Vector3d hit(picker_->GetPickPosition());
  const auto face = faces_.row(picker_->GetCellId());
  int best = face(0);
  for (int k = 1; k < 3; ++k)
    if ((positions_.row(face(k)).transpose() - hit).squaredNorm() <
        (positions_.row(best).transpose() - hit).squaredNorm())
      best = face(k);
  return best;
}

int MeshView::nodeNear(const QPoint& position, double max_pixels) const {
  const double ratio = renderPixelRatio();
  const int* size = renderWindow()->GetSize();
  const double x = position.x() * ratio, y = size[1] - 1 - position.y() * ratio;
  // Among the nodes within reach of the cursor, the one closest to the viewer wins.
  int best = -1;
  double nearest_depth = 2;
  for (Eigen::Index l = 0; l < graph_nodes_.rows(); ++l) {
    renderer_->SetWorldPoint(graph_nodes_(l, 0), graph_nodes_(l, 1), graph_nodes_(l, 2), 1.0);
    renderer_->WorldToDisplay();
    const double* d = renderer_->GetDisplayPoint();
    if (std::hypot(d[0] - x, d[1] - y) <= max_pixels * ratio && d[2] < nearest_depth) {
      best = static_cast<int>(l);
      nearest_depth = d[2];
    }
  }
  return best;
}

Eigen::Vector3d MeshView::worldAtDepthOf(const Eigen::Vector3d& anchor, const QPoint& position) const {
  renderer_->SetWorldPoint(anchor.x(), anchor.y(), anchor.z(), 1.0);
  renderer_->WorldToDisplay();
  const double depth = renderer_->GetDisplayPoint()[2];
  const double ratio = renderPixelRatio();
  const int* size = renderWindow()->GetSize();
  renderer_->SetDisplayPoint(position.x() * ratio, size[1] - 1 - position.y() * ratio, depth);
  renderer_->DisplayToWorld();
  const double* w = renderer_->GetWorldPoint();
  return Eigen::Vector3d(w[0], w[1], w[2]) / (w[3] != 0 ? w[3] : 1.0);
}

void MeshView::mousePressEvent(QMouseEvent* event) {
  press_position_ = event->position().toPoint();
  if (handle_mode_ && graph_visible_ && event->button() == Qt::LeftButton) {
    const bool additive = event->modifiers() & Qt::ShiftModifier;
    if (event->modifiers() & Qt::ControlModifier) {
      selection_box_->show(QRect(press_position_, QSize()), size());
      requestRender();
      return;
    }
    pressed_node_ = nodeNear(press_position_, 14);
    if (pressed_node_ >= 0) {
      drag_anchor_ = graph_nodes_.row(pressed_node_).transpose();
      dragging_selection_ = false;
      emit nodePressed(pressed_node_, additive);
      return;
    }
  }
  VtkGlWidget::mousePressEvent(event);
}

void MeshView::mouseMoveEvent(QMouseEvent* event) {
  const QPoint position = event->position().toPoint();
  if (selection_box_->isVisible()) {
    selection_box_->show(QRect(press_position_, position), size());
    requestRender();
    return;
  }
  if (pressed_node_ >= 0) {
    if (!dragging_selection_ && (position - press_position_).manhattanLength() < 3) return;
    if (!dragging_selection_) {
      dragging_selection_ = true;
      emit selectionDragStarted(pressed_node_);
    }
    emit selectionDragMoved(worldAtDepthOf(drag_anchor_, position) - drag_anchor_);
    return;
  }
  VtkGlWidget::mouseMoveEvent(event);
  if (event->buttons() == Qt::NoButton) emit vertexHovered(pickVertex(position));
}

void MeshView::mouseReleaseEvent(QMouseEvent* event) {
  const QPoint position = event->position().toPoint();
  const bool additive = event->modifiers() & Qt::ShiftModifier;
  if (selection_box_->isVisible()) {
    selection_box_->hide();
    requestRender();
    emit nodesBoxSelected(nodesInRect(QRect(press_position_, position)), additive);
    return;
  }
  if (pressed_node_ >= 0) {
    pressed_node_ = -1;
    if (dragging_selection_) {
      dragging_selection_ = false;
      emit selectionDragFinished();
    }
    return;
  }
  VtkGlWidget::mouseReleaseEvent(event);
  if (handle_mode_ && graph_visible_ && event->button() == Qt::LeftButton &&
      (position - press_position_).manhattanLength() < 4)
    emit emptySpaceClicked(additive);
  if (event->button() == Qt::LeftButton && (position - press_position_).manhattanLength() < 4)
    emit vertexClicked(pickVertex(position));
}

}  // namespace demea::studio
