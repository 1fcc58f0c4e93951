// render_dataset_png DATASET_DIR OUT.png SPLIT:INDEX [SPLIT:INDEX ...] [--size W H] [--edges]
// Renders dataset samples side by side (flat grey, headlight, each framed on its own) to a PNG.
// Run under xvfb-run on machines without a display.
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"

namespace {

vtkNew<vtkPolyData> to_polydata(const demea::Vertices& V, const demea::Faces& F) {
  vtkNew<vtkPolyData> poly;
  vtkNew<vtkPoints> points;
  for (Eigen::Index i = 0; i < V.rows(); ++i) points->InsertNextPoint(V(i, 0), V(i, 1), V(i, 2));
  vtkNew<vtkCellArray> cells;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const vtkIdType ids[3] = {F(f, 0), F(f, 1), F(f, 2)};
    cells->InsertNextCell(3, ids);
  }
  poly->SetPoints(points);
  poly->SetPolys(cells);
  return poly;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  int width = 320, height = 320;
  const auto edges_flag = std::find(args.begin(), args.end(), "--edges");
  const bool edges = edges_flag != args.end();
  if (edges) args.erase(edges_flag);
  for (size_t i = 0; i + 2 < args.size(); ++i)
    if (args[i] == "--size") {
      width = std::stoi(args[i + 1]);
      height = std::stoi(args[i + 2]);
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 3);
      break;
    }
  if (args.size() < 3) {
    std::cerr << "usage: render_dataset_png DATASET_DIR OUT.png SPLIT:INDEX... [--size W H]\n";
    return 2;
  }
  try {
    const demea::Dataset dataset = demea::Dataset::open(args[0]);
    const size_t n = args.size() - 2;
    vtkNew<vtkRenderWindow> window;
    window->SetOffScreenRendering(1);
    window->SetSize(width * static_cast<int>(n), height);
    for (size_t k = 0; k < n; ++k) {
      const std::string& spec = args[k + 2];
      const size_t colon = spec.find(':');
      const bool test = spec.substr(0, colon) == "test";
      const long index = std::stol(spec.substr(colon + 1));
      const demea::NpyArray& split = test ? dataset.test() : dataset.train();
      if (index < 0 || index >= split.samples()) throw demea::Error(spec, "sample index out of range");
      vtkNew<vtkPolyDataNormals> normals;
      normals->SetInputData(to_polydata(split.sample_vertices(index), dataset.template_mesh().F));
      normals->SplittingOff();
      vtkNew<vtkPolyDataMapper> mapper;
      mapper->SetInputConnection(normals->GetOutputPort());
      vtkNew<vtkActor> actor;
      actor->SetMapper(mapper);
      actor->GetProperty()->SetColor(0.85, 0.85, 0.82);
      actor->GetProperty()->SetSpecular(0.2);
      actor->GetProperty()->SetEdgeVisibility(edges);
      actor->GetProperty()->SetEdgeColor(0.55, 0.55, 0.55);
      actor->GetProperty()->SetLineWidth(0.5);
      actor->GetProperty()->BackfaceCullingOff();
      vtkNew<vtkRenderer> renderer;
      renderer->AddActor(actor);
      renderer->SetBackground(1, 1, 1);
      renderer->SetViewport(double(k) / n, 0, double(k + 1) / n, 1);
      vtkCamera* camera = renderer->GetActiveCamera();
      camera->SetPosition(1, 0.8, 1.6);  // y up, looking slightly down
      camera->SetFocalPoint(0, 0, 0);
      camera->SetViewUp(0, 1, 0);
      renderer->ResetCamera();
      camera->Zoom(1.1);
      window->AddRenderer(renderer);
    }
    window->Render();
    vtkNew<vtkWindowToImageFilter> image;
    image->SetInput(window);
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName(args[1].c_str());
    writer->SetInputConnection(image->GetOutputPort());
    writer->Write();
  } catch (const std::exception& e) {
    std::cerr << "render_dataset_png: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
