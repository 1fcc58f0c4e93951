#pragma once
// Rendered-image comparison for the GUI tests.
#include <QImage>
#include <QString>

namespace demea::studio::testing {

struct ImageDifference {
  double mean_abs = 1;          // mean absolute channel difference, 0..1
  double changed_fraction = 1;  // pixels whose largest channel difference exceeds 24/255
};

// Compares same-sized images (a size mismatch is a full difference).
ImageDifference compare_images(const QImage& a, const QImage& b);
// Per-pixel absolute difference, amplified 4x, for inspecting failures.
QImage difference_image(const QImage& a, const QImage& b);

// Compares `image` with baselines/<name>.png; on failure writes <name>-actual.png and
// <name>-diff.png next to the test binary and returns a message, otherwise an empty string.
// With DEMEA_UPDATE_BASELINES=1 in the environment the baseline is rewritten instead.
QString check_against_baseline(const QImage& image, const QString& name, double max_changed_fraction = 0.01);

}  // namespace demea::studio::testing
