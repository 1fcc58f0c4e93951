#pragma once
// The export button of the sequence panels: a menu with every animation format the registered
// writers handle (animated glTF, PC2 and MDD point caches with their base mesh, OBJ frames in a
// folder, plugins' formats), each in the format's own axes and units. Every entry ends in
// export_to(target), the file path or the folder (demea::export_animation tells them apart).
#include <QFileDialog>
#include <QMenu>
#include <QPushButton>
#include <functional>

#include "export_choices.hpp"

namespace demea::studio {

inline void attach_sequence_export_menu(QPushButton* button, const QString& stem,
                                        std::function<void(const QString&)> export_to) {
  auto* menu = new QMenu(button);
  for (const ExportFormat& format : export_formats(ExportKind::Animation)) {
    QObject::connect(menu->addAction(format.label + QStringLiteral("…")), &QAction::triggered, button,
                     [button, stem, export_to, format] {
                       QString target;
                       if (format.extension.isEmpty()) {
                         target = QFileDialog::getExistingDirectory(button, QObject::tr("Folder for the OBJ frames"));
                       } else {
                         target = QFileDialog::getSaveFileName(button, QObject::tr("Export animation"),
                                                               stem + format.extension,
                                                               QStringLiteral("%1 (*%2)").arg(format.label, format.extension));
                         if (!target.isEmpty()) target = with_extension(target, format);
                       }
                       if (!target.isEmpty()) export_to(target);
                     });
  }
  button->setMenu(menu);
}

}  // namespace demea::studio
