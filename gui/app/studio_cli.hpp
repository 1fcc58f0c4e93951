#pragma once
// Command line of demea-studio: `demea-studio [FILE]`, `--selftest DIR`.
#include <QApplication>

namespace demea::studio {

// Registers Studio's icons (the resource lives in a static library).
void init_studio_resources();

int run_studio(QApplication& app);

// Opens the demo model (or `file`), exercises every panel, writes one screenshot per panel to
// `dir`; returns 0 only if every step worked.
int run_selftest(const QString& dir, const QString& file);

}  // namespace demea::studio
