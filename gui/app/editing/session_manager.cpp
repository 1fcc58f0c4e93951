#include "editing/session_manager.hpp"

#include <QCoreApplication>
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

QString autosave_folder() {
  return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation)).filePath("autosave");
}

// Autosaves record the writer's process and the session they belong to.
bool writer_alive(const nlohmann::json& j) {
  const long long pid = j.value("autosave_pid", 0LL);
  return pid > 0 && pid != static_cast<long long>(getpid()) && ::kill(static_cast<pid_t>(pid), 0) == 0;
}

nlohmann::json read_json(const QString& path) {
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
  connect(&timer_, &QTimer::timeout, this, [this] {
    try {
      autosaveNow();
    } catch (const std::exception& e) {
      emit failed(tr("Autosave failed"), QString::fromStdString(e.what()));
    }
  });
  connect(edit_, &EditController::edited, this, [this] { dirty_since_autosave_ = true; });
  timer_.start();
}

SessionManager::~SessionManager() { removeAutosave(); }

EditingSession SessionManager::current() const {
  EditingSession session;
  session.bundle_path = QFileInfo(bundle_path_()).absoluteFilePath().toStdString();
  try {
    session.bundle_sha256 = file_sha256(session.bundle_path);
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

void SessionManager::save(const QString& path) {
  if (!edit_->active()) throw Error(path.toStdString(), "no model is open, so there is no editing session to save");
  save_session(path.toStdString(), current());
  removeAutosave();
  session_path_ = QFileInfo(path).absoluteFilePath();
  edit_->undoStack()->setClean();
  dirty_since_autosave_ = false;
  emit saved(session_path_);
}

void SessionManager::applySession(const EditingSession& session) {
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
    view_->update();
  }
}

void SessionManager::setKeyframes(std::vector<Keyframe> keys) {
  keyframes_ = std::move(keys);
  dirty_since_autosave_ = true;
  emit keyframesChanged();
}

void SessionManager::open(const QString& path) {
  const EditingSession session = load_session(path.toStdString());
  applySession(session);
  session_path_ = QFileInfo(path).absoluteFilePath();
  dirty_since_autosave_ = false;
}

QString SessionManager::autosavePath() const {
  if (!session_path_.isEmpty()) return session_path_ + kAutosaveSuffix;
  return QDir(autosave_folder()).filePath(QString("unsaved-%1%2").arg(getpid()).arg(kSessionSuffix));
}

void SessionManager::setAutosaveInterval(int milliseconds) { timer_.setInterval(milliseconds); }

bool SessionManager::autosaveNow() {
  if (!edit_->active() || !dirty_since_autosave_ || edit_->undoStack()->isClean()) return false;
  const QString path = autosavePath();
  QDir().mkpath(QFileInfo(path).absolutePath());
  nlohmann::json j = session_to_json(current());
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
  applySession(session_from_json(j, autosave_path.toStdString()));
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
