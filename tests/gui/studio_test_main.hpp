#pragma once
// The main() of every Studio GUI test: the OpenGL format VTK needs and shared contexts (both before
// the application exists), Studio's application and resources, then the QtTest object.
#include <QSurfaceFormat>
#include <QtTest>
#include <cstdlib>
#include <functional>

#include "studio_application.hpp"
#include "studio_cli.hpp"
#include "vtk_gl_widget.hpp"

namespace demea::studio {

// A wait's limit in milliseconds times DEMEA_TEST_TIME_SCALE, which tests/gui/CMakeLists.txt sets
// for the sanitized builds (they run a real training many times slower). The limit only guards
// against a hang; no test measures speed with it.
inline int scaled_wait_ms(int ms) {
  const char* text = std::getenv("DEMEA_TEST_TIME_SCALE");
  const int scale = text ? std::atoi(text) : 1;
  return scale > 1 ? ms * scale : ms;
}

// `before_tests` runs once the application exists; a non-negative result is the exit code
// instead of running the tests (a child process of a test, for example).
template <class Test>
int run_studio_tests(int argc, char** argv, const std::function<int()>& before_tests = {}) {
  QSurfaceFormat::setDefaultFormat(VtkGlWidget::defaultFormat());
  QApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
  StudioApplication app(argc, argv);
  init_studio_resources();
  if (before_tests) {
    const int exit_code = before_tests();
    if (exit_code >= 0) return exit_code;
  }
  Test test;
  return QTest::qExec(&test, argc, argv);
}

}  // namespace demea::studio
