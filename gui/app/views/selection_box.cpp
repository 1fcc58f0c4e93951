#include "views/selection_box.hpp"

#include <algorithm>
#include <vtkActor2D.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>

namespace demea::studio {

namespace {

vtkSmartPointer<vtkActor2D> box_actor(vtkPoints* corners, bool outline) {
  vtkNew<vtkCellArray> cells;
  const vtkIdType loop[5] = {0, 1, 2, 3, 0};
  cells->InsertNextCell(outline ? 5 : 4, loop);
  vtkNew<vtkPolyData> box;
  box->SetPoints(corners);
  if (outline) box->SetLines(cells);
  else box->SetPolys(cells);
  vtkNew<vtkCoordinate> normalized;
  normalized->SetCoordinateSystemToNormalizedViewport();
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(box);
  mapper->SetTransformCoordinate(normalized);
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.20, 0.45, 0.85);
  actor->GetProperty()->SetOpacity(outline ? 1.0 : 0.18);
  actor->GetProperty()->SetLineWidth(1.5);
  actor->VisibilityOff();
  return actor;
}

}  // namespace

SelectionBox::SelectionBox(vtkRenderer* renderer) : renderer_(renderer) {
  corners_ = vtkSmartPointer<vtkPoints>::New();
  corners_->SetNumberOfPoints(4);
  for (int k = 0; k < 4; ++k) corners_->SetPoint(k, 0, 0, 0);
  fill_ = box_actor(corners_, false);
  outline_ = box_actor(corners_, true);
  renderer_->AddActor2D(fill_);
  renderer_->AddActor2D(outline_);
}

SelectionBox::~SelectionBox() {
  renderer_->RemoveActor2D(fill_);
  renderer_->RemoveActor2D(outline_);
}

void SelectionBox::show(const QRect& rect, const QSize& widget_size) {
  rect_ = rect.normalized();
  const double w = std::max(1, widget_size.width()), h = std::max(1, widget_size.height());
  const double left = rect_.left() / w, right = (rect_.right() + 1) / w;
  const double top = 1.0 - rect_.top() / h, bottom = 1.0 - (rect_.bottom() + 1) / h;
  corners_->SetPoint(0, left, bottom, 0);
  corners_->SetPoint(1, right, bottom, 0);
  corners_->SetPoint(2, right, top, 0);
  corners_->SetPoint(3, left, top, 0);
  corners_->Modified();
  visible_ = true;
  fill_->VisibilityOn();
  outline_->VisibilityOn();
}

void SelectionBox::hide() {
  visible_ = false;
  fill_->VisibilityOff();
  outline_->VisibilityOff();
}

}  // namespace demea::studio
