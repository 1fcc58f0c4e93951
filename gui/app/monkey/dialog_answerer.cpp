#include "monkey/dialog_answerer.hpp"

#include <QAbstractButton>
#include <QApplication>
#include <QComboBox>
#include <QFileDialog>
#include <QInputDialog>
#include <QMenu>
#include <QMessageBox>
#include <QProgressDialog>
#include <QRegularExpression>
#include <iostream>

#include "dialogs/export_dialog.hpp"

namespace demea::studio {

namespace {

std::string text_of(const QString& text) { return QString(text).remove('&').simplified().toStdString(); }

}  // namespace

DialogAnswerer::DialogAnswerer(Pools pools, QObject* parent) : QObject(parent), pools_(std::move(pools)) {
  timer_.setInterval(30);
  connect(&timer_, &QTimer::timeout, this, &DialogAnswerer::tick);
  timer_.start();
}

void DialogAnswerer::reseed(unsigned seed) { rng_.seed(seed); }

std::vector<std::string> DialogAnswerer::takeMessages() {
  std::vector<std::string> out;
  out.swap(messages_);
  return out;
}

std::string DialogAnswerer::pick(const std::vector<std::string>& from) {
  if (from.empty()) return {};
  return from[std::uniform_int_distribution<size_t>(0, from.size() - 1)(rng_)];
}

std::string DialogAnswerer::targetName(const QString& suffix) {
  return "monkey-" + std::to_string(names_++ % 5) + (suffix.isEmpty() ? "" : "." + suffix.toStdString());
}

void DialogAnswerer::cancelProgress() {
  // Progress dialogs: Cancel within a few ticks (after at most 3 s), as an impatient user would.
  std::map<QWidget*, int> seen;
  for (QWidget* top : QApplication::topLevelWidgets()) {
    auto* progress = qobject_cast<QProgressDialog*>(top);
    if (!progress || !progress->isVisible()) continue;
    const int ticks = progress_ticks_.count(progress) ? progress_ticks_[progress] + 1 : 0;
    seen[progress] = ticks;
    if (ticks > 100 || std::uniform_int_distribution<int>(0, 9)(rng_) == 0) {
      ++answered_["progress dialog cancelled"];
      std::cout << "  dialog: cancelled progress \"" << text_of(progress->labelText()) << "\"" << std::endl;
      progress->cancel();
    }
  }
  progress_ticks_ = std::move(seen);
}

void DialogAnswerer::tick() {
  cancelProgress();
  // A popup menu (a tool button's menu, a combo box's list) runs its own event loop too: a user picks
  // one of its entries or clicks away.
  if (QWidget* popup = QApplication::activePopupWidget()) {
    if (popup != current_) {
      current_ = popup;
      ticks_seen_ = 0;
      ticks_to_wait_ = std::uniform_int_distribution<int>(0, 4)(rng_);
    }
    if (ticks_seen_++ < ticks_to_wait_) return;
    ++answered_["popup"];
    QAction* chosen = nullptr;
    if (auto* menu = qobject_cast<QMenu*>(popup)) {
      std::vector<QAction*> entries;
      for (QAction* action : menu->actions())
        if (action->isEnabled() && action->isVisible() && !action->isSeparator() && !action->menu()) entries.push_back(action);
      if (!entries.empty() && std::uniform_int_distribution<int>(0, 3)(rng_) > 0)
        chosen = entries[std::uniform_int_distribution<size_t>(0, entries.size() - 1)(rng_)];
    }
    std::cout << "  dialog: popup " << popup->metaObject()->className() << " -> "
              << (chosen ? text_of(chosen->text()) : std::string("closed")) << std::endl;
    popup->close();
    if (chosen) QTimer::singleShot(0, chosen, &QAction::trigger);  // its dialogs, if any, outside this slot
    return;
  }
  QWidget* modal = QApplication::activeModalWidget();
  if (!modal || !modal->isVisible() || qobject_cast<QProgressDialog*>(modal)) return;
  if (modal != current_) {
    current_ = modal;
    ticks_seen_ = attempts_ = 0;
    ticks_to_wait_ = std::uniform_int_distribution<int>(0, 4)(rng_);
  }
  if (ticks_seen_++ < ticks_to_wait_) return;
  ticks_seen_ = 0;
  ++attempts_;
  // Answered from a single-shot timer, not inside this one's slot: an answer may open a dialog of
  // its own (a file dialog's "replace it?"), whose event loop would otherwise never see this timer
  // again (Qt does not deliver a timer to its slot while that slot runs).
  QTimer::singleShot(0, this, [this, dialog = QPointer<QWidget>(modal)] {
    if (dialog && dialog->isVisible()) answer(dialog);
  });
}

void DialogAnswerer::answer(QWidget* dialog) {
  std::uniform_real_distribution<double> chance(0, 1);
  if (auto* box = qobject_cast<QMessageBox*>(dialog)) {
    messages_.push_back(text_of(box->text()));
    QList<QAbstractButton*> buttons = box->buttons();
    if (buttons.isEmpty()) {
      box->close();
      return;
    }
    QAbstractButton* button = buttons[std::uniform_int_distribution<int>(0, static_cast<int>(buttons.size()) - 1)(rng_)];
    if (restore_recovery_ && box->objectName() == "recoveryOffer")
      for (QAbstractButton* b : buttons)
        if (b->text() == QObject::tr("Restore")) button = b;
    ++answered_["message box"];
    std::cout << "  dialog: \"" << text_of(box->windowTitle()) << "\": " << text_of(box->text()).substr(0, 300) << " -> "
              << text_of(button->text()) << std::endl;
    button->click();
    return;
  }
  if (auto* files = qobject_cast<QFileDialog*>(dialog)) {
    ++answered_["file dialog"];
    if (attempts_ > 3 || chance(rng_) < 0.2) {
      std::cout << "  dialog: file dialog \"" << text_of(files->windowTitle()) << "\" -> Cancel" << std::endl;
      return files->reject();
    }
    std::string path;
    if (files->fileMode() == QFileDialog::Directory) {
      path = pick(pools_.folders_to_open);
    } else if (files->acceptMode() == QFileDialog::AcceptSave) {
      QString suffix = files->defaultSuffix();
      if (suffix.isEmpty()) {
        const QString filter = files->selectedNameFilter();
        const int star = filter.indexOf("*.");
        if (star >= 0) suffix = filter.mid(star + 2).section(QRegularExpression("[ );]"), 0, 0);
      }
      path = pick(pools_.folders_to_write) + "/" + targetName(suffix);
    } else {
      path = pick(pools_.files_to_open ? pools_.files_to_open() : std::vector<std::string>{});
    }
    std::cout << "  dialog: file dialog \"" << text_of(files->windowTitle()) << "\" -> " << path << std::endl;
    files->selectFile(QString::fromStdString(path));
    static_cast<QDialog*>(files)->accept();  // QFileDialog's own accept checks the choice
    return;
  }
  if (auto* input = qobject_cast<QInputDialog*>(dialog)) {
    ++answered_["input dialog"];
    if (chance(rng_) < 0.4) return input->reject();
    if (input->inputMode() == QInputDialog::IntInput)
      input->setIntValue(std::uniform_int_distribution<int>(input->intMinimum(), std::max(input->intMinimum(), input->intMaximum()))(rng_));
    return input->accept();
  }
  if (auto* exporter = qobject_cast<ExportDialog*>(dialog)) {
    ++answered_["export dialog"];
    if (attempts_ > 3 || chance(rng_) < 0.25) {
      std::cout << "  dialog: export dialog -> Cancel" << std::endl;
      return exporter->reject();
    }
    if (auto* format = exporter->findChild<QComboBox*>(); format && format->count() > 0)
      format->setCurrentIndex(std::uniform_int_distribution<int>(0, format->count() - 1)(rng_));
    exporter->setPath(QString::fromStdString(pick(pools_.folders_to_write) + "/" + targetName({})));
    std::cout << "  dialog: export dialog -> " << exporter->path().toStdString() << std::endl;
    return exporter->accept();
  }
  if (auto* other = qobject_cast<QDialog*>(dialog)) {
    ++answered_["other dialog"];
    std::cout << "  dialog: " << other->metaObject()->className() << " \"" << text_of(other->windowTitle()) << "\"" << std::endl;
    return chance(rng_) < 0.5 ? other->reject() : other->accept();
  }
  ++answered_["other modal window"];
  dialog->close();
}

}  // namespace demea::studio
