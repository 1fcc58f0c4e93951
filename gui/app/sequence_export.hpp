#pragma once
// The export button of the sequence panels: a menu offering one animated glTF file (morph targets,
// for Blender and game engines) or numbered OBJ files in a folder. Both end in export_to(target),
// where target is the .glb path or the folder (demea::save_sequence tells them apart).
#include <QFileDialog>
#include <QMenu>
#include <QPushButton>
#include <functional>

namespace demea::studio {

inline void attach_sequence_export_menu(QPushButton* button, const QString& stem,
                                        std::function<void(const QString&)> export_to) {
  auto* menu = new QMenu(button);
  QObject::connect(menu->addAction(QObject::tr("Animated glTF (.glb)…")), &QAction::triggered, button,
                   [button, stem, export_to] {
                     QString path = QFileDialog::getSaveFileName(button, QObject::tr("Export animation"), stem + ".glb",
                                                                 QObject::tr("glTF binary (*.glb)"));
                     if (path.isEmpty()) return;
                     if (!path.endsWith(".glb", Qt::CaseInsensitive)) path += ".glb";
                     export_to(path);
                   });
  QObject::connect(menu->addAction(QObject::tr("OBJ frames in a folder…")), &QAction::triggered, button,
                   [button, export_to] {
                     const QString dir = QFileDialog::getExistingDirectory(button, QObject::tr("Folder for the OBJ frames"));
                     if (!dir.isEmpty()) export_to(dir);
                   });
  button->setMenu(menu);
}

}  // namespace demea::studio
