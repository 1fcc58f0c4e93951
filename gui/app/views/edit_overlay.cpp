#include "views/edit_overlay.hpp"

#include <algorithm>

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkCubeSource.h>
#include <vtkGlyph3DMapper.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

namespace demea::studio {

namespace {

vtkSmartPointer<vtkActor> glyph_actor(vtkPolyData* points, vtkAlgorithm* source, double r, double g, double b) {
  vtkNew<vtkGlyph3DMapper> mapper;
  mapper->SetInputData(points);
  mapper->SetSourceConnection(source->GetOutputPort());
  mapper->ScalingOn();  // ScaleFactor applies only with scaling on; no per-point data scales
  mapper->SetScaleModeToNoDataScaling();
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetSpecular(0.3);
  return actor;
}

void set_points(vtkPolyData* data, const std::vector<Eigen::Vector3d>& positions) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  for (const auto& p : positions) points->InsertNextPoint(p.data());
  data->SetPoints(points);
  data->Modified();
}

void set_glyph_size(vtkActor* actor, double size) {
  vtkGlyph3DMapper::SafeDownCast(actor->GetMapper())->SetScaleFactor(size);
}

}  // namespace

EditOverlay::EditOverlay(vtkRenderer* scene) : scene_(scene) {
  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->SetLayer(1);
  renderer_->InteractiveOff();
  renderer_->PreserveDepthBufferOff();
  if (vtkRenderWindow* window = scene_->GetRenderWindow()) {
    window->SetNumberOfLayers(std::max(2, window->GetNumberOfLayers()));
    window->AddRenderer(renderer_);
  }
  followCamera();
  selected_ = vtkSmartPointer<vtkPolyData>::New();
  pinned_ = vtkSmartPointer<vtkPolyData>::New();
  targets_ = vtkSmartPointer<vtkPolyData>::New();
  links_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkSphereSource> sphere;
  sphere->SetThetaResolution(14);
  sphere->SetPhiResolution(10);
  vtkNew<vtkCubeSource> cube;
  selected_actor_ = glyph_actor(selected_, sphere, 1.0, 0.72, 0.0);
  selected_actor_->GetProperty()->SetSpecular(0.1);
  pinned_actor_ = glyph_actor(pinned_, cube, 0.10, 0.35, 0.95);
  target_actor_ = glyph_actor(targets_, sphere, 0.10, 0.80, 0.30);
  vtkNew<vtkPolyDataMapper> link_mapper;
  link_mapper->SetInputData(links_);
  link_mapper->ScalarVisibilityOff();
  link_actor_ = vtkSmartPointer<vtkActor>::New();
  link_actor_->SetMapper(link_mapper);
  link_actor_->GetProperty()->SetColor(0.05, 0.55, 0.20);
  link_actor_->GetProperty()->SetLineWidth(4.0);
  link_actor_->GetProperty()->LightingOff();
  for (vtkActor* actor : {selected_actor_.Get(), pinned_actor_.Get(), target_actor_.Get(), link_actor_.Get()}) {
    actor->VisibilityOff();
    renderer_->AddActor(actor);
  }
}

EditOverlay::~EditOverlay() {
  if (vtkRenderWindow* window = renderer_->GetRenderWindow()) window->RemoveRenderer(renderer_);
}

void EditOverlay::followCamera() { renderer_->SetActiveCamera(scene_->GetActiveCamera()); }

void EditOverlay::show(const Vertices& nodes, const EditMarkers& markers, double node_size) {
  const auto inside = [&](int node) { return node >= 0 && node < nodes.rows(); };
  std::vector<Eigen::Vector3d> selected, pinned, targets;
  for (int node : markers.selected)
    if (inside(node)) selected.push_back(nodes.row(node).transpose());
  for (int node : markers.pinned)
    if (inside(node)) pinned.push_back(nodes.row(node).transpose());
  vtkNew<vtkPoints> link_points;
  link_points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  std::vector<const HandleMarker*> shown;
  for (const HandleMarker& handle : markers.handles) {
    if (!inside(handle.node)) continue;
    targets.push_back(handle.target);
    const Eigen::Vector3d from = nodes.row(handle.node).transpose();
    const vtkIdType ids[2] = {link_points->InsertNextPoint(from.data()), link_points->InsertNextPoint(handle.target.data())};
    lines->InsertNextCell(2, ids);
    shown.push_back(&handle);
  }
  set_points(selected_, selected);
  set_points(pinned_, pinned);
  set_points(targets_, targets);
  links_->SetPoints(link_points);
  links_->SetLines(lines);
  links_->Modified();
  // Marks several times a graph node's size, so they read at a glance over the graph.
  set_glyph_size(selected_actor_, node_size * 2.4);
  set_glyph_size(pinned_actor_, node_size * 2.2);
  set_glyph_size(target_actor_, node_size * 2.0);

  // Residual labels for the handles furthest from their targets only: a box selection of hundreds
  // of nodes dragged at once made as many text actors, and each frame then took up to a second on
  // the software renderer (found by --monkey, issue 31). The rest keep their target and link.
  if (shown.size() > kMaxResidualLabels) {
    std::partial_sort(shown.begin(), shown.begin() + kMaxResidualLabels, shown.end(),
                      [](const HandleMarker* a, const HandleMarker* b) { return a->residual > b->residual; });
    shown.resize(kMaxResidualLabels);
  }
  while (labels_.size() < shown.size()) {
    auto label = vtkSmartPointer<vtkTextActor>::New();
    label->GetTextProperty()->SetFontSize(16);
    label->GetTextProperty()->BoldOn();
    label->GetTextProperty()->SetColor(0.02, 0.35, 0.10);
    label->GetTextProperty()->SetBackgroundColor(1, 1, 1);
    label->GetTextProperty()->SetBackgroundOpacity(0.75);
    // A few pixels right of and above the target it names (display offset from a world anchor).
    vtkNew<vtkCoordinate> anchor;
    anchor->SetCoordinateSystemToWorld();
    label->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
    label->GetPositionCoordinate()->SetReferenceCoordinate(anchor);
    label->GetPositionCoordinate()->SetValue(10, 4);
    renderer_->AddActor2D(label);
    labels_.push_back(label);
  }
  visible_labels_ = static_cast<int>(shown.size());
  for (size_t k = 0; k < labels_.size(); ++k) {
    vtkTextActor* label = labels_[k];
    if (k >= shown.size()) {
      label->VisibilityOff();
      continue;
    }
    const HandleMarker& handle = *shown[k];
    const QByteArray text = QString("%1 %2").arg(handle.residual, 0, 'g', 2).arg(markers.units).toUtf8();
    label->SetInput(text.constData());
    label->GetPositionCoordinate()->GetReferenceCoordinate()->SetValue(handle.target.x(), handle.target.y(),
                                                                       handle.target.z());
    label->SetVisibility(visible_);
  }
  selected_actor_->SetVisibility(visible_ && !selected.empty());
  pinned_actor_->SetVisibility(visible_ && !pinned.empty());
  target_actor_->SetVisibility(visible_ && !targets.empty());
  link_actor_->SetVisibility(visible_ && !targets.empty());
}

void EditOverlay::setVisible(bool on) {
  visible_ = on;
  if (!on) {
    for (vtkActor* actor : {selected_actor_.Get(), pinned_actor_.Get(), target_actor_.Get(), link_actor_.Get()})
      actor->VisibilityOff();
    for (auto& label : labels_) label->VisibilityOff();
  }
}

}  // namespace demea::studio
