#include "studio_cli.hpp"

#include <QCommandLineParser>
#include <QFileInfo>
#include <QTimer>
#include <iostream>

#include "main_window.hpp"
#include "studio_icons.hpp"

// The icons live in the static Studio library; their resource must be registered explicitly.
static void register_studio_resources() { Q_INIT_RESOURCE(icons); }

namespace demea::studio {

void init_studio_resources() { register_studio_resources(); }

const HelpPage& studio_help_page() {
  static const HelpPage page{
      "demea-studio",
      "[FILE] [--image PNG | --image-sequence DIR] [--selftest DIR [--dataset DIR]] [--bench BUNDLE [--moves N]] [--soak N [--soak-limit KIB]] [--monkey N [--seed S] [--monkey-dir DIR] | --monkey-restore --monkey-dir DIR] [--help] [--man] [--version]",
      "explore, compare and edit DEMEA mesh autoencoder models",
      {{"FILE", "", "the shipped demo model", "A model bundle (.demea) or a mesh file (.obj, .ply, .glb, ...) to open"}},
      {{"--image", "PNG", "", "With an image-to-mesh FILE (demea train-image): reconstruct this depth or RGB image, "
                                 "with the error heatmap when its image set (images.json) knows the ground truth (also with --selftest)"},
       {"--image-sequence", "DIR", "", "With an image-to-mesh FILE: reconstruct the PNG frames of DIR (sorted by name) "
                                       "as a sequence to play, smooth and export"},
       {"--selftest", "DIR", "", "Open FILE or the demo model, exercise every panel, write one screenshot per panel to DIR, exit"},
       {"--dataset", "DIR", "", "With --selftest: a dataset folder for the test-split evaluation"},
       {"--bench", "BUNDLE", "", "Measure slider-to-screen latency and event-loop blocking for BUNDLE, print, exit"},
       {"--moves", "N", "100", "Slider moves for --bench"},
       {"--soak", "N", "", "After a warm-up, make N slider moves, N/10 ED-node handle drags and N/100 (at least 10) open/close cycles of FILE or the demo model, sample the resident memory once Studio has gone idle and released its free memory, print each phase's slope, exit"},
       {"--soak-limit", "KIB", "256", "With --soak or --monkey: the steepest rise of the resident set's floor that passes, in KiB per 1000 operations (a rise within 256 KiB passes)"},
       {"--monkey", "N", "", "Perform N random user actions (menus, buttons, sliders, drags and pins, the latent map, docks, undo/redo, "
                             "sessions, shipped and deliberately bad files, exports to good, full and read-only folders; dialogs answered "
                             "at random) on FILE or the demo model, checking after each: no crash, no event-loop block over "
                             "--monkey-hang-ms, no uncaught exception, the view the decode of the edit's pose, no file written outside "
                             "the sandbox's folders, the memory floor; HOME and XDG folders point into the sandbox; prints every action, exit 0 if nothing was found"},
       {"--seed", "S", "1", "With --monkey: the seed; the same seed replays the same actions"},
       {"--monkey-dir", "DIR", "", "With --monkey or --monkey-restore: the sandbox folder (default: a new one in the temporary folder)"},
       {"--monkey-hang-ms", "MS", "1000", "With --monkey: the longest event-loop block that passes"},
       {"--monkey-pause-ms", "MS", "0", "With --monkey: pause this long after each action, as a user does"},
       {"--monkey-state-log", "FILE", "", "With --monkey: append a digest of what a crash recovery would restore to FILE at every change"},
       {"--monkey-restore", "", "", "Start as after a crash in the --monkey-dir sandbox: answer the recovery offer Restore, print RESTORED and a digest of the restored session, exit"},
       {"--help", "", "", "Print this help and exit"},
       {"--man", "", "", "Print the man page (roff) and exit"},
       {"--version", "", "", "Print the version and exit"}},
      "demea-studio /usr/share/demea/models/hand-demea-8.demea"};
  return page;
}

int run_text_only_options(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << help_text(studio_help_page());
      return 0;
    }
    if (arg == "--man") {
      std::cout << manual_page("demea-studio", DEMEA_VERSION, studio_help_page().summary,
                               "DEMEA Studio is the desktop tool over the DEMEA engine: open a model bundle and move "
                               "through its latent space, see error heatmaps against the test set, interpolate, "
                               "transfer deformations, drag ED-graph handles and compare models. Without FILE it opens "
                               "the shipped demo model; a missing test set can be regenerated from the bundle's "
                               "provenance.",
                               {studio_help_page()},
                               {{"DEMEA_RESOURCE_DIR", "", "",
                                 "Folder with the shipped demo models and hand asset; by default share/demea beside "
                                 "the installed program"}});
      return 0;
    }
    if (arg == "--version") {
      std::cout << "demea-studio " << DEMEA_VERSION << "\n";
      return 0;
    }
  }
  return -1;
}

int run_studio(QApplication& app) {
  init_studio_resources();
  QApplication::setApplicationName("demea-studio");
  QApplication::setOrganizationName("DEMEA");
  QApplication::setApplicationVersion(DEMEA_VERSION);
  QApplication::setDesktopFileName("io.github.demea_studio.Studio");
  QApplication::setWindowIcon(studio_icon(StudioIcon::App));
  QCommandLineParser parser;
  parser.setApplicationDescription(QString::fromStdString(studio_help_page().summary));
  for (const HelpOption& option : studio_help_page().options) {
    if (option.value.empty()) continue;  // --help, --man, --version: run_text_only_options
    parser.addOption(QCommandLineOption(QString::fromStdString(option.name.substr(2)),
                                        QString::fromStdString(option.description),
                                        QString::fromStdString(option.value), QString::fromStdString(option.default_value)));
  }
  parser.addOption(QCommandLineOption("monkey-restore", "start after a killed --monkey run: restore its autosave"));
  parser.addPositionalArgument("file", QString::fromStdString(studio_help_page().arguments.at(0).description), "[FILE]");
  parser.process(app);
  const QString selftest = parser.value("selftest"), bench = parser.value("bench");
  const QString file = parser.positionalArguments().value(0);
  const QString image = parser.value("image"), image_sequence = parser.value("image-sequence");
  if (!selftest.isEmpty())
    return run_selftest(selftest, file, parser.value("dataset"), image.isEmpty() ? image_sequence : image, image.isEmpty());
  if (!bench.isEmpty()) return run_bench(bench, std::max(1, parser.value("moves").toInt()));
  if (parser.isSet("soak")) return run_soak(file, std::max(1, parser.value("soak").toInt()), parser.value("soak-limit").toDouble());
  if (parser.isSet("monkey-restore")) return run_monkey_restore();
  if (parser.isSet("monkey")) {
    MonkeyOptions options;
    options.actions = std::max(0LL, parser.value("monkey").toLongLong());
    options.seed = parser.value("seed").toUInt();
    options.file = file;
    options.memory_limit_kib = parser.value("soak-limit").toDouble();
    options.hang_ms = std::max(1, parser.value("monkey-hang-ms").toInt());
    options.state_log = parser.value("monkey-state-log");
    options.pause_ms = std::max(0, parser.value("monkey-pause-ms").toInt());
    return run_monkey(options);
  }

  MainWindow window;
  window.show();
  // Open after the event loop starts, so that a failure dialog has a visible parent.
  QTimer::singleShot(0, &window, [&window, file, image, image_sequence] {
    bool opened = true;
    if (file.isEmpty()) window.openDefaultDocument();
    else opened = window.openFile(file);
    if (opened && !image.isEmpty()) window.openImage(image);  // a dialog says why without an image model
    else if (opened && !image_sequence.isEmpty()) window.openImageSequence(image_sequence);
    window.offerRecovery();  // an autosave left by a crash: Restore or Discard
  });
  return app.exec();
}

}  // namespace demea::studio
