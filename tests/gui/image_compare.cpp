#include "image_compare.hpp"

#include <QCoreApplication>
#include <QDir>
#include <algorithm>
#include <cstdlib>

namespace demea::studio::testing {

ImageDifference compare_images(const QImage& a_in, const QImage& b_in) {
  if (a_in.size() != b_in.size() || a_in.isNull()) return {};
  const QImage a = a_in.convertToFormat(QImage::Format_RGB32), b = b_in.convertToFormat(QImage::Format_RGB32);
  double total = 0;
  long long changed = 0;
  for (int y = 0; y < a.height(); ++y) {
    const auto* pa = reinterpret_cast<const QRgb*>(a.constScanLine(y));
    const auto* pb = reinterpret_cast<const QRgb*>(b.constScanLine(y));
    for (int x = 0; x < a.width(); ++x) {
      const int dr = std::abs(qRed(pa[x]) - qRed(pb[x])), dg = std::abs(qGreen(pa[x]) - qGreen(pb[x])),
                db = std::abs(qBlue(pa[x]) - qBlue(pb[x]));
      total += dr + dg + db;
      if (std::max({dr, dg, db}) > 24) ++changed;
    }
  }
  const double pixels = static_cast<double>(a.width()) * a.height();
  return {total / (pixels * 3 * 255), static_cast<double>(changed) / pixels};
}

QImage difference_image(const QImage& a_in, const QImage& b_in) {
  const QImage a = a_in.convertToFormat(QImage::Format_RGB32);
  const QImage b = b_in.convertToFormat(QImage::Format_RGB32).scaled(a.size());
  QImage out(a.size(), QImage::Format_RGB32);
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const QRgb pa = a.pixel(x, y), pb = b.pixel(x, y);
      auto amplify = [](int d) { return std::min(255, 4 * std::abs(d)); };
      out.setPixel(x, y, qRgb(amplify(qRed(pa) - qRed(pb)), amplify(qGreen(pa) - qGreen(pb)),
                              amplify(qBlue(pa) - qBlue(pb))));
    }
  return out;
}

QString check_against_baseline(const QImage& image, const QString& name, double max_changed_fraction) {
  const QString baseline_path = QDir(DEMEA_GUI_BASELINE_DIR).filePath(name + ".png");
  if (qEnvironmentVariableIntValue("DEMEA_UPDATE_BASELINES") == 1) {
    image.save(baseline_path);
    return {};
  }
  const QImage baseline(baseline_path);
  const QDir out(QCoreApplication::applicationDirPath());
  if (baseline.isNull()) {
    image.save(out.filePath(name + "-actual.png"));
    return QString("missing baseline %1 (run with DEMEA_UPDATE_BASELINES=1 to create it)").arg(baseline_path);
  }
  const ImageDifference d = compare_images(image, baseline);
  if (d.changed_fraction <= max_changed_fraction) return {};
  image.save(out.filePath(name + "-actual.png"));
  if (image.size() == baseline.size()) difference_image(image, baseline).save(out.filePath(name + "-diff.png"));
  return QString("%1 differs from its baseline: %2% of pixels changed (limit %3%), mean difference %4; "
                 "wrote %1-actual.png and %1-diff.png to %5")
      .arg(name).arg(100 * d.changed_fraction, 0, 'f', 2).arg(100 * max_changed_fraction, 0, 'f', 2)
      .arg(d.mean_abs, 0, 'f', 4).arg(out.path());
}

}  // namespace demea::studio::testing
