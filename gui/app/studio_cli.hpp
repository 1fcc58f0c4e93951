#pragma once
// Command line of demea-studio: `demea-studio [FILE]`, `--selftest DIR`, `--bench BUNDLE`, `--soak N`, `--monkey N`, `--help`, `--man`.
#include <QApplication>

#include "demea/core/help_page.hpp"

namespace demea::studio {

// Registers Studio's icons (the resource lives in a static library).
void init_studio_resources();

// Options, arguments and example of demea-studio: --help, the man page and the parser all use it.
const HelpPage& studio_help_page();

// --help/-h, --man and --version need no display, so they run before the QApplication exists:
// prints and returns 0 when one is in argv, else returns -1.
int run_text_only_options(int argc, char** argv);

int run_studio(QApplication& app);

// Opens the demo model (or `file`), exercises every panel, writes one screenshot per panel to
// `dir`; with `dataset_dir` also evaluates the comparison on its test split; with `image` (a PNG,
// or with image_sequence a folder of them) reconstructs it with `file`, an image-to-mesh bundle.
// Returns 0 only if every step worked.
int run_selftest(const QString& dir, const QString& file, const QString& dataset_dir = {}, const QString& image = {},
                 bool image_sequence = false);

// Moves latent sliders `moves` times, each after the previous frame was shown, and prints the
// slider-to-screen latency (median, p95) and the longest event-loop block; 0 unless a move
// produced no frame.
int run_bench(const QString& bundle, int moves);

// Makes `moves` slider moves, moves / 10 handle drags (each undone) and moves / 100 (at least
// 10) open/close cycles of `file` (empty: the demo model), sampling the resident memory after
// each phase's warm-up (200 moves, 50 drags, 3 cycles); prints each phase's slope and returns 0
// only if none exceeds `limit_kib` KiB per 1000 operations and every operation finished.
int run_soak(const QString& file, int moves, double limit_kib);

// --monkey N (monkey/monkey.cpp): N random user actions on the main window, in the sandbox that
// main() prepared (monkey/monkey_sandbox.hpp), each checked; prints a line per action (seed,
// index, action, what it did) and a summary; 0 only if nothing was found.
struct MonkeyOptions {
  long long actions = 0;
  unsigned seed = 1;
  QString file;                   // opened first (empty: the demo model)
  double memory_limit_kib = 256;  // the soak's floor rule, KiB per 1000 actions
  int hang_ms = 1000;             // the longest event-loop block that passes
  QString state_log;              // "STATE <monotonic ms> <digest>" lines for the kill test
  int pause_ms = 0;               // a user's pause after each action
};
int run_monkey(const MonkeyOptions& options);
// --monkey-restore: a start after a killed --monkey run (the same --monkey-dir): answers the
// crash-recovery offer with Restore and prints "RESTORED <digest>" (or "RESTORED none").
int run_monkey_restore();

}  // namespace demea::studio
