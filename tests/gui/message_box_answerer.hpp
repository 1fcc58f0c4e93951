#pragma once
// For GUI tests of a window that is not headless (errors are dialogs, as a user sees them): a
// timer that accepts every visible QMessageBox and keeps its text. A modal dialog runs its own
// event loop, in which the timer still fires.
#include <QApplication>
#include <QMessageBox>
#include <QStringList>
#include <QTimer>

namespace demea::studio {

inline void answer_message_boxes(QTimer& timer, QStringList& texts) {
  timer.setInterval(50);
  QObject::connect(&timer, &QTimer::timeout, &timer, [&texts] {
    for (QWidget* widget : QApplication::topLevelWidgets())
      if (auto* box = qobject_cast<QMessageBox*>(widget); box && box->isVisible()) {
        texts << box->text();
        box->accept();
      }
  });
  timer.start();
}

}  // namespace demea::studio
