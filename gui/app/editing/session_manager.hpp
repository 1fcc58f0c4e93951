#pragma once
// SessionManager: saving and opening editing sessions (editing/session_file), autosave every
// couple of minutes, and crash recovery. The autosave of a saved session lies beside it
// ("<session>.autosave"); that of an unsaved one in the user's data folder
// (QStandardPaths::AppDataLocation/autosave). A clean shutdown removes it, so an autosave found at
// start-up whose writer is gone was left by a crash and is offered for Restore or Discard.
// Besides the periodic autosave, a change is autosaved a few seconds after it happened
// (kQuickAutosaveMs), so a crash loses at most those seconds; the autosave also holds the undo
// history (its last kAutosavedSteps steps), which Restore rebuilds.
#include <QObject>
#include <QString>
#include <QStringList>
#include <QTimer>
#include <functional>

#include "editing/session_file.hpp"

namespace demea::studio {

class EditController;
class MeshView;

class SessionManager : public QObject {
  Q_OBJECT
 public:
  static constexpr int kDefaultAutosaveMs = 2 * 60 * 1000;
  // A change is autosaved this long after it (DEMEA_STUDIO_QUICK_AUTOSAVE_MS overrides; 0 turns
  // it off): the first change starts the wait, later ones ride along, so a long drag is still
  // saved every few seconds.
  static constexpr int kQuickAutosaveMs = 3000;
  static constexpr int kAutosavedSteps = 50;
  // open_bundle opens a bundle in the window (false after it has shown why not); bundle_path
  // names the open one ("" for none).
  SessionManager(EditController* edit, MeshView* view, std::function<bool(const QString&)> open_bundle,
                 std::function<QString()> bundle_path, QObject* parent = nullptr);
  ~SessionManager() override;  // a clean end: removes this session's autosave

  // Throws demea::Error naming the file; the window turns that into a dialog.
  void save(const QString& path);
  void open(const QString& path);
  const QString& sessionPath() const { return session_path_; }
  EditingSession current() const;
  // The undo stack's steps, the last max_steps of them (fewer when older ones fall off), and how
  // many of those are done.
  EditHistory history(int max_steps = kAutosavedSteps) const;

  QString autosavePath() const;
  void setAutosaveInterval(int milliseconds);
  int autosaveInterval() const { return timer_.interval(); }
  // Writes the autosave if anything changed since the last one; true if it wrote.
  bool autosaveNow();
  // A bundle was opened or closed: the session starts unsaved.
  void documentChanged();

  // Autosaves left behind by sessions that did not end cleanly.
  static QStringList pendingRecoveries();
  // Opens a left-behind autosave (its bundle too) and removes it; throws demea::Error.
  void restore(const QString& autosave_path);
  static void discard(const QString& autosave_path);

  // The session's keyframes: the one copy the timeline shows and the session file holds.
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  void setKeyframes(std::vector<Keyframe> keys);

 signals:
  void saved(const QString& path);
  void keyframesChanged();
  void autosaved(const QString& path);
  void failed(const QString& title, const QString& message);

 private:
  void applySession(const EditingSession& session, const std::string& where);  // throws Error(where, ...)
  void rebuildHistory(const EditHistory& history, const EditSnapshot& current);
  void removeAutosave();
  void changed();  // something to autosave: starts the quick autosave's wait
  std::string bundleSha256(const std::string& path) const;  // cached per file, size and time

  EditController* edit_;
  MeshView* view_;
  std::function<bool(const QString&)> open_bundle_;
  std::function<QString()> bundle_path_;
  QString session_path_;
  QString written_autosave_;  // the autosave file this instance wrote last
  std::vector<Keyframe> keyframes_;
  bool dirty_since_autosave_ = false;
  QTimer timer_, quick_timer_;
  mutable std::string sha_key_, sha_;
};

}  // namespace demea::studio
