#include "editing/session_manager.hpp"

#include <QCoreApplication>
#include <QDateTime>
#include <QUndoStack>
#include <algorithm>
#include <optional>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QSettings>
#include <QStandardPaths>
#include <csignal>
#include <fstream>
#include <sys/types.h>
#include <unistd.h>
#include <vtkCamera.h>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"
#include "editing/edit_commands.hpp"
#include "editing/edit_controller.hpp"
#include "views/mesh_view.hpp"

namespace demea::studio {

namespace {

constexpr const char* kAutosaveSuffix = ".autosave";

constexpr const char* kRecoveryIndexKey = "recovery/autosaves";  // autosaves beside saved sessions

void index_autosave(const QString& path, bool add) {
  QSettings settings;
  QStringList paths = settings.value(kRecoveryIndexKey).toStringList();
  paths.removeAll(path);
  if (add) paths.prepend(path);
  settings.setValue(kRecoveryIndexKey, paths);
}

// The quick autosave runs unless its interval is 0 (DEMEA_STUDIO_QUICK_AUTOSAVE_MS=0).
bool ok_to_quick_autosave(const QTimer& timer) { return timer.interval() > 0; }

QString autosave_folder() {
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)).filePath("autosave");
}

// Autosaves record the writer's process and the session they belong to.
bool writer_alive(const nlohmann::json& j) {
  const long long pid = j.value("autosave_pid", 0LL);
  return pid > 0 && pid != static_cast<long long>(getpid()) && ::kill(static_cast<pid_t>(pid), 0) == 0;
}

nlohmann::json read_json(const QString& path) {
  refuse_special_file(path.toStdString());
  std::ifstream in(path.toStdString());
  if (!in) throw Error(path.toStdString(), "cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path.toStdString(), std::string("is not JSON: ") + e.what());
  }
}

}  // namespace

SessionManager::SessionManager(EditController* edit, MeshView* view, std::function<bool(const QString&)> open_bundle,
                               std::function<QString()> bundle_path, QObject* parent)
    : QObject(parent), edit_(edit), view_(view), open_bundle_(std::move(open_bundle)), bundle_path_(std::move(bundle_path)) {
  bool ok = false;
  const int interval = qEnvironmentVariableIntValue("DEMEA_STUDIO_AUTOSAVE_MS", &ok);
  timer_.setInterval(ok && interval > 0 ? interval : kDefaultAutosaveMs);
  const int quick = qEnvironmentVariableIntValue("DEMEA_STUDIO_QUICK_AUTOSAVE_MS", &ok);
  quick_timer_.setInterval(ok && quick >= 0 ? quick : kQuickAutosaveMs);
  quick_timer_.setSingleShot(true);
  const auto autosave = [this] {
    try {
      autosaveNow();
    } catch (const std::exception& e) {
      emit failed(tr("Autosave failed"), QString::fromStdString(e.what()));
    }
  };
  connect(&timer_, &QTimer::timeout, this, autosave);
  connect(&quick_timer_, &QTimer::timeout, this, autosave);
  connect(edit_, &EditController::edited, this, &SessionManager::changed);
  // Undo and redo of a step that changed nothing in the state still move the history.
  connect(edit_->undoStack(), &QUndoStack::indexChanged, this, &SessionManager::changed);
  timer_.start();
}

void SessionManager::changed() {
  dirty_since_autosave_ = true;
  if (!ok_to_quick_autosave(quick_timer_)) return;
  if (!quick_timer_.isActive()) quick_timer_.start();
}

SessionManager::~SessionManager() { removeAutosave(); }

EditingSession SessionManager::current() const {
  EditingSession session;
  session.bundle_path = QFileInfo(bundle_path_()).absoluteFilePath().toStdString();
  try {
    session.bundle_sha256 = bundleSha256(session.bundle_path);
  } catch (const std::exception&) {
    session.bundle_sha256.clear();  // the bundle went away: the session still records its path
  }
  session.edit = edit_->state().snapshot();
  session.keyframes = keyframes_;
  CameraState camera;
  vtkCamera* c = view_->camera();
  c->GetPosition(camera.position.data());
  c->GetFocalPoint(camera.focal_point.data());
  c->GetViewUp(camera.view_up.data());
  camera.view_angle = c->GetViewAngle();
  session.camera = camera;
  return session;
}

std::string SessionManager::bundleSha256(const std::string& path) const {
  // The autosave runs every few seconds while editing: the bundle (megabytes) is hashed once, and
  // again only when its size or time changes.
  const QFileInfo info(QString::fromStdString(path));
  const std::string key = path + "|" + std::to_string(info.size()) + "|" +
                          std::to_string(info.lastModified().toMSecsSinceEpoch());
  if (key != sha_key_ || sha_.empty()) {
    sha_ = file_sha256(path);
    sha_key_ = key;
  }
  return sha_;
}

EditHistory SessionManager::history(int max_steps) const {
  EditHistory history;
  const QUndoStack* stack = edit_->undoStack();
  const int first = std::max(0, stack->count() - max_steps);
  for (int i = first; i < stack->count(); ++i) {
    HistoryStep step;
    step.text = stack->text(i).toStdString();
    if (const auto* e = dynamic_cast<const EditStepCommand*>(stack->command(i))) {
      step.edit_before = e->before();
      step.edit_after = e->after();
    } else if (const auto* k = dynamic_cast<const KeyframesStepCommand*>(stack->command(i))) {
      step.keyframes = true;
      step.keys_before = k->before();
      step.keys_after = k->after();
    } else {
      continue;
    }
    history.steps.push_back(std::move(step));
  }
  history.index = std::clamp(stack->index() - first, 0, static_cast<int>(history.steps.size()));
  return history;
}

void SessionManager::rebuildHistory(const EditHistory& history, const EditSnapshot& current) {
  QUndoStack* stack = edit_->undoStack();
  stack->clear();
  for (const HistoryStep& step : history.steps) {
    if (step.keyframes)
      stack->push(new KeyframesStepCommand(QString::fromStdString(step.text), step.keys_before, step.keys_after,
                                           [this](const std::vector<Keyframe>& k) { setKeyframes(k); }));
    else
      stack->push(edit_->restoredStep(QString::fromStdString(step.text), step.edit_before, step.edit_after));
  }
  // Pushing did nothing (a step's first redo is the edit that already happened); undoing the steps
  // after the index shows their earlier values, which must end at the autosaved edit.
  const std::vector<Keyframe> keys = keyframes_;
  stack->setIndex(history.index);
  edit_->showSnapshot(current);
  keyframes_ = keys;
  emit keyframesChanged();
}

void SessionManager::save(const QString& path) {
  if (!edit_->active()) throw Error(path.toStdString(), "no model is open, so there is no editing session to save");
  save_session(path.toStdString(), current());
  removeAutosave();
  session_path_ = QFileInfo(path).absoluteFilePath();
  edit_->undoStack()->setClean();
  dirty_since_autosave_ = false;
  emit saved(session_path_);
}

void SessionManager::applySession(const EditingSession& session, const std::string& where) {
  const QString bundle = QString::fromStdString(session.bundle_path);
  if (!QFileInfo::exists(bundle))
    throw Error(bundle.toStdString(), "(the session's model bundle) does not exist");
  if (!session.bundle_sha256.empty() && file_sha256(session.bundle_path) != session.bundle_sha256)
    throw Error(bundle.toStdString(), "has changed since the session was saved (its SHA-256 differs)");
  if (QFileInfo(bundle_path_()).absoluteFilePath() != QFileInfo(bundle).absoluteFilePath() || !edit_->active())
    if (!open_bundle_(bundle)) throw Error(bundle.toStdString(), "cannot be opened");
  const EditSnapshot& snapshot = session.edit;
  if (snapshot.pose.latent.size() != edit_->state().pose().latent.size())
    throw Error(bundle.toStdString(), "has latent size " + std::to_string(edit_->state().pose().latent.size()) +
                                          ", the session's latent has " + std::to_string(snapshot.pose.latent.size()));
  // What a session file may say but no model can show (found by --monkey, issue 31): a latent whose
  // decode is not finite (3e38 in every dimension drew a mesh of NaNs), pins and handles on nodes
  // the graph does not have.
  if (const std::string why = edit_->unusableReason(snapshot); !why.empty()) throw Error(where, why);
  for (size_t k = 0; k < session.keyframes.size(); ++k)
    if (!edit_->decodesFinite(session.keyframes[k].pose))
      throw Error(where, "keyframe " + std::to_string(k) + " decodes to a mesh with coordinates that are not finite");
  edit_->loadSnapshot(snapshot);
  keyframes_ = session.keyframes;
  emit keyframesChanged();
  if (session.camera) {
    vtkCamera* c = view_->camera();
    c->SetPosition(session.camera->position.data());
    c->SetFocalPoint(session.camera->focal_point.data());
    c->SetViewUp(session.camera->view_up.data());
    c->SetViewAngle(session.camera->view_angle);
    view_->renderer()->ResetCameraClippingRange();
    view_->requestRender();
  }
}

void SessionManager::setKeyframes(std::vector<Keyframe> keys) {
  keyframes_ = std::move(keys);
  dirty_since_autosave_ = true;
  emit keyframesChanged();
}

void SessionManager::open(const QString& path) {
  const EditingSession session = load_session(path.toStdString());
  applySession(session, path.toStdString());
  session_path_ = QFileInfo(path).absoluteFilePath();
  dirty_since_autosave_ = false;
}

QString SessionManager::autosavePath() const {
  if (!session_path_.isEmpty()) return session_path_ + kAutosaveSuffix;
  return QDir(autosave_folder()).filePath(QString("unsaved-%1%2").arg(getpid()).arg(kSessionSuffix));
}

void SessionManager::setAutosaveInterval(int milliseconds) { timer_.setInterval(milliseconds); }

bool SessionManager::autosaveNow() {
  if (!edit_->active() || !dirty_since_autosave_) return false;
  if (edit_->undoStack()->isClean()) {
    // Back where the session was saved (or the bundle opened): nothing is left to recover, and an
    // older autosave would offer a state the artist has undone.
    removeAutosave();
    dirty_since_autosave_ = false;
    return false;
  }
  const QString path = autosavePath();
  QDir().mkpath(QFileInfo(path).absolutePath());
  nlohmann::json j = session_to_json(current());
  j["history"] = history_to_json(history());
  j["autosave_of"] = session_path_.isEmpty() ? nlohmann::json(nullptr) : nlohmann::json(session_path_.toStdString());
  j["autosave_pid"] = static_cast<long long>(getpid());
  const std::string text = j.dump(2) + "\n";
  write_file_atomically(path.toStdString(), [&](std::ostream& out) { out << text; });
  if (!written_autosave_.isEmpty() && written_autosave_ != path) removeAutosave();
  written_autosave_ = path;
  if (!session_path_.isEmpty()) index_autosave(path, true);
  dirty_since_autosave_ = false;
  emit autosaved(path);
  return true;
}

void SessionManager::removeAutosave() {
  if (written_autosave_.isEmpty()) return;
  QFile::remove(written_autosave_);
  index_autosave(written_autosave_, false);
  written_autosave_.clear();
}

void SessionManager::documentChanged() {
  removeAutosave();
  session_path_.clear();
  keyframes_.clear();
  dirty_since_autosave_ = false;
  emit keyframesChanged();
}

QStringList SessionManager::pendingRecoveries() {
  QStringList found, candidates;
  const QDir folder(autosave_folder());
  for (const QString& name : folder.entryList({QString("*") + kSessionSuffix}, QDir::Files, QDir::Time))
    candidates << folder.filePath(name);
  for (const QString& path : QSettings().value(kRecoveryIndexKey).toStringList())
    if (QFileInfo::exists(path)) candidates << path;
  for (const QString& path : candidates) {
    try {
      if (!writer_alive(read_json(path))) found << path;
    } catch (const std::exception&) {
      found << path;  // unreadable: still offered, so that Discard can remove it
    }
  }
  return found;
}

void SessionManager::restore(const QString& autosave_path) {
  const nlohmann::json j = read_json(autosave_path);
  const EditingSession session = session_from_json(j, autosave_path.toStdString());
  std::optional<EditHistory> history;
  if (j.contains("history")) history = history_from_json(j.at("history"), autosave_path.toStdString());
  applySession(session, autosave_path.toStdString());
  if (history) rebuildHistory(*history, session.edit);
  session_path_ = j.contains("autosave_of") && j.at("autosave_of").is_string()
                      ? QString::fromStdString(j.at("autosave_of").get<std::string>())
                      : QString();
  discard(autosave_path);
  // The restored edit is not saved anywhere yet: modified until the artist saves it.
  edit_->undoStack()->resetClean();
  dirty_since_autosave_ = true;
}

void SessionManager::discard(const QString& autosave_path) {
  QFile::remove(autosave_path);
  index_autosave(autosave_path, false);
}

}  // namespace demea::studio
