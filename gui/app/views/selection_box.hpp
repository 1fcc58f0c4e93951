#pragma once
// SelectionBox: the rectangle of a Ctrl-drag box selection, drawn by VTK over a MeshView (a Qt
// rubber band widget would sit under the view's native window). An outline over a translucent
// fill, placed in the renderer's normalized viewport, so it stays put in quick frames.
#include <QRect>
#include <QSize>
#include <vtkSmartPointer.h>

class vtkActor2D;
class vtkPoints;
class vtkRenderer;

namespace demea::studio {

class SelectionBox {
 public:
  explicit SelectionBox(vtkRenderer* renderer);
  ~SelectionBox();
  SelectionBox(const SelectionBox&) = delete;
  SelectionBox& operator=(const SelectionBox&) = delete;

  // Shows `rect` (widget pixels, any corner order) over a widget of `widget_size`.
  void show(const QRect& rect, const QSize& widget_size);
  void hide();
  bool isVisible() const { return visible_; }
  // The rectangle shown last, normalized.
  QRect rect() const { return rect_; }

 private:
  vtkRenderer* renderer_;
  vtkSmartPointer<vtkPoints> corners_;
  vtkSmartPointer<vtkActor2D> fill_, outline_;
  QRect rect_;
  bool visible_ = false;
};

}  // namespace demea::studio
