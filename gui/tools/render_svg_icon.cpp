// demea-render-icon SVG SIZE OUT.png: renders the SVG into a SIZE x SIZE PNG (the hicolor icons
// are made from resources/icons/demea-studio.svg at build time). Writes OUT.png.tmp, then renames.
#include <QDir>
#include <QFileInfo>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QSvgRenderer>
#include <cstdio>

int main(int argc, char** argv) {
  qputenv("QT_QPA_PLATFORM", "offscreen");  // a build machine has no display
  QGuiApplication app(argc, argv);
  if (argc != 4) {
    std::fprintf(stderr, "usage: demea-render-icon SVG SIZE OUT.png\n");
    return 2;
  }
  const QString svg = QString::fromLocal8Bit(argv[1]), out = QString::fromLocal8Bit(argv[3]);
  const int size = QString(argv[2]).toInt();
  QSvgRenderer renderer(svg);
  if (!renderer.isValid() || size <= 0) {
    std::fprintf(stderr, "demea-render-icon: %s: not a valid SVG or size %s\n", argv[1], argv[2]);
    return 1;
  }
  QImage image(size, size, QImage::Format_ARGB32_Premultiplied);
  image.fill(Qt::transparent);
  QPainter painter(&image);
  renderer.render(&painter);
  painter.end();
  QDir().mkpath(QFileInfo(out).absolutePath());
  const QString temp = out + ".tmp";
  if (!image.save(temp, "PNG") || (QFile::exists(out) && !QFile::remove(out)) || !QFile::rename(temp, out)) {
    std::fprintf(stderr, "demea-render-icon: %s: cannot write\n", argv[3]);
    return 1;
  }
  return 0;
}
