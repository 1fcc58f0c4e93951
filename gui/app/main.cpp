// demea-studio: the desktop tool over the DEMEA engine.
#include <malloc.h>

#include <QApplication>
#include <QSurfaceFormat>

#include "studio_cli.hpp"
#include "vtk_gl_widget.hpp"

int main(int argc, char** argv) {
  // Decoded meshes are freed and reallocated every frame; glibc would otherwise trim and
  // re-fault them each time (see engine/cli/main.cpp).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  QSurfaceFormat::setDefaultFormat(demea::studio::VtkGlWidget::defaultFormat());
  QApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
  QApplication app(argc, argv);
  return demea::studio::run_studio(app);
}
