#include "studio_cli.hpp"

#include <QCommandLineParser>
#include <QFileInfo>
#include <QIcon>
#include <QTimer>

#include "main_window.hpp"

// The icons live in the static Studio library; their resource must be registered explicitly.
static void register_studio_resources() { Q_INIT_RESOURCE(icons); }

namespace demea::studio {

void init_studio_resources() { register_studio_resources(); }

int run_studio(QApplication& app) {
  init_studio_resources();
  QApplication::setApplicationName("demea-studio");
  QApplication::setOrganizationName("DEMEA");
  QApplication::setApplicationVersion(DEMEA_VERSION);
  QApplication::setWindowIcon(QIcon(":/icons/demea-studio.svg"));
  QCommandLineParser parser;
  parser.setApplicationDescription("DEMEA Studio: explore deep mesh autoencoders with embedded deformation");
  parser.addHelpOption();
  parser.addVersionOption();
  QCommandLineOption selftest("selftest", "Exercise every panel, write screenshots to DIR, exit.", "DIR");
  parser.addOption(selftest);
  QCommandLineOption bench("bench", "Measure slider-to-screen latency and event-loop blocking for BUNDLE, print, exit.",
                           "BUNDLE");
  parser.addOption(bench);
  QCommandLineOption dataset("dataset", "With --selftest: a dataset folder for the test-split evaluation.", "DIR");
  parser.addOption(dataset);
  QCommandLineOption moves("moves", "Slider moves for --bench (default 100).", "N", "100");
  parser.addOption(moves);
  parser.addPositionalArgument("file", "A model bundle (.demea) or a mesh file to open.", "[FILE]");
  parser.process(app);
  const QString file = parser.positionalArguments().value(0);
  if (parser.isSet(selftest)) return run_selftest(parser.value(selftest), file, parser.value(dataset));
  if (parser.isSet(bench)) return run_bench(parser.value(bench), std::max(1, parser.value(moves).toInt()));

  MainWindow window;
  window.show();
  // Open after the event loop starts, so that a failure dialog has a visible parent.
  QTimer::singleShot(0, &window, [&window, file] {
    if (file.isEmpty()) window.openDefaultDocument();
    else window.openFile(file);
    window.offerRecovery();  // an autosave left by a crash: Restore or Discard
  });
  return app.exec();
}

}  // namespace demea::studio
