#pragma once
// What the model tests share: the gui_tiny_bundle fixture's bundle and dataset (environment
// DEMEA_TEST_BUNDLE, DEMEA_TEST_DATA) and the headless main window they drive.
#include <QFile>
#include <QStandardPaths>
#include <QString>
#include <memory>

#include "main_window.hpp"

namespace demea::studio {

struct TinyBundle {
  QString bundle, data;
  bool present() const { return !bundle.isEmpty() && QFile::exists(bundle) && !data.isEmpty(); }
};

// Also puts QStandardPaths in test mode, so settings and autosaves stay out of the user's folders.
inline TinyBundle tiny_bundle_from_environment() {
  QStandardPaths::setTestModeEnabled(true);
  return {qEnvironmentVariable("DEMEA_TEST_BUNDLE"), qEnvironmentVariable("DEMEA_TEST_DATA")};
}

// A shown 1400 x 900 main window that reports errors on stderr instead of in dialogs.
inline std::unique_ptr<MainWindow> headless_main_window() {
  auto window = std::make_unique<MainWindow>();
  window->setHeadless(true);
  window->resize(1400, 900);
  window->show();
  return window;
}

}  // namespace demea::studio
