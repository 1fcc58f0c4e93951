// demea-studio: the desktop tool over the DEMEA engine.
#include <QSurfaceFormat>

#include "demea/core/process.hpp"
#if DEMEA_STUDIO_WITH_MODEL && !DEMEA_STUDIO_SANITIZED
#include "demea/nn/tensor_memory.hpp"
#endif
#include "studio_application.hpp"
#include "monkey/monkey_sandbox.hpp"
#include "studio_cli.hpp"
#include "vtk_gl_widget.hpp"

int main(int argc, char** argv) {
  if (const int code = demea::studio::run_text_only_options(argc, argv); code >= 0) return code;
  // --monkey: HOME, XDG folders and TMPDIR into its sandbox, before anything reads them.
  demea::studio::prepare_monkey_sandbox(argc, argv);
  demea::keep_large_allocations();
  demea::share_one_heap();  // the idle release then reaches all free memory (docs/reliability.md, Monkey)
#if DEMEA_STUDIO_WITH_MODEL && !DEMEA_STUDIO_SANITIZED
  demea::cache_tensor_blocks();  // drags and decodes reuse their tensors' blocks (docs/reliability.md, Soak)
#endif
  QSurfaceFormat::setDefaultFormat(demea::studio::VtkGlWidget::defaultFormat());
  QApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
  demea::studio::StudioApplication app(argc, argv);
  return demea::studio::run_studio(app);
}
