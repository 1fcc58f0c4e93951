#pragma once
// Answers Studio's dialogs the way a random user would, so that a --monkey run needs no person: a
// timer (it still fires inside a modal dialog's own event loop) finds the active modal dialog and,
// after a few ticks, clicks one of a message box's buttons, picks a file for a file dialog (from
// the run's files, or a target in a good, full or read-only folder), fills or dismisses an
// export or input dialog, and cancels progress dialogs. Its choices come from its own generator,
// seeded per action, so a seed replays the same answers.
#include <QObject>
#include <QPointer>
#include <QTimer>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

class QWidget;

namespace demea::studio {

class DialogAnswerer : public QObject {
 public:
  struct Pools {
    std::function<std::vector<std::string>()> files_to_open;  // asked at each dialog (saved sessions join it)
    std::vector<std::string> folders_to_open;
    std::vector<std::string> folders_to_write;  // good, full, read-only
  };
  explicit DialogAnswerer(Pools pools, QObject* parent = nullptr);

  // The generator for the dialogs of the next action.
  void reseed(unsigned seed);
  // Recovery mode (--monkey-restore): the crash-recovery offer is answered Restore.
  void setRestoreRecovery(bool on) { restore_recovery_ = on; }
  // Dialogs answered, by kind ("message box", "file dialog", ...).
  const std::map<std::string, long long>& answered() const { return answered_; }
  // The texts of the message boxes answered since the last call (errors Studio showed).
  std::vector<std::string> takeMessages();

 private:
  void tick();
  void answer(QWidget* dialog);
  void cancelProgress();
  std::string pick(const std::vector<std::string>& from);
  std::string targetName(const QString& suffix);

  Pools pools_;
  QTimer timer_;
  std::mt19937 rng_;
  QPointer<QWidget> current_;
  int ticks_seen_ = 0, ticks_to_wait_ = 0, attempts_ = 0;
  long long names_ = 0;
  bool restore_recovery_ = false;
  std::map<std::string, long long> answered_;
  std::vector<std::string> messages_;
  std::map<QWidget*, int> progress_ticks_;
};

}  // namespace demea::studio
