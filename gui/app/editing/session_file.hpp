#pragma once
// Editing sessions as readable JSON: the bundle (path and SHA-256), the edit (latent, free-ED
// transforms, handles, pins, solver), the keyframes and the camera. Written atomically
// (demea/io/atomic_file.hpp), so a crash mid-save leaves the previous file.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "editing/edit_snapshot.hpp"
#include "editing/keyframes.hpp"

namespace demea::studio {

struct CameraState {
  Eigen::Vector3d position = Eigen::Vector3d::UnitZ(), focal_point = Eigen::Vector3d::Zero(),
                  view_up = Eigen::Vector3d::UnitY();
  double view_angle = 30.0;
};


struct EditingSession {
  std::string bundle_path;    // absolute
  std::string bundle_sha256;  // hex, of the bundle file when the session was written
  EditSnapshot edit;
  std::vector<Keyframe> keyframes;
  std::optional<CameraState> camera;
};

inline constexpr const char* kSessionFormat = "demea-studio-session";
inline constexpr int kSessionVersion = 1;
inline constexpr const char* kSessionSuffix = ".demea-session";

// The undo history of an edit, as an autosave keeps it for crash recovery: each step's values
// before and after (an edit snapshot, or the keyframes), and how many of them are done.
struct HistoryStep {
  std::string text;
  bool keyframes = false;  // a keyframe step (keys_*), else an edit step (edit_*)
  EditSnapshot edit_before, edit_after;
  std::vector<Keyframe> keys_before, keys_after;
};
struct EditHistory {
  std::vector<HistoryStep> steps;
  int index = 0;  // the steps done (QUndoStack::index); the rest are undone, ready to redo
};

nlohmann::json session_to_json(const EditingSession& session);
// Throws demea::Error(where, ...) naming what is missing or malformed.
EditingSession session_from_json(const nlohmann::json& j, const std::string& where);
// Pose on its own (keyframes use it too).
nlohmann::json pose_to_json(const Pose& pose);
Pose pose_from_json(const nlohmann::json& j, const std::string& where);
// The edit's fields of a session ("pose", "handles", "pins", "solver"), and the keyframes' list.
nlohmann::json snapshot_to_json(const EditSnapshot& snapshot);
EditSnapshot snapshot_from_json(const nlohmann::json& j, const std::string& where);
nlohmann::json keyframes_to_json(const std::vector<Keyframe>& keys);
std::vector<Keyframe> keyframes_from_json(const nlohmann::json& keys, const std::string& where);
// {"snapshots": [...], "steps": [{"text", "before", "after"} or {"text", "keyframes_before",
// "keyframes_after"}], "index": n}; throws demea::Error(where, ...) for a malformed one.
nlohmann::json history_to_json(const EditHistory& history);
EditHistory history_from_json(const nlohmann::json& j, const std::string& where);

void save_session(const std::string& path, const EditingSession& session);  // atomic; throws demea::Error(path, ...)
EditingSession load_session(const std::string& path);                      // throws demea::Error(path, ...)

// Throws demea::Error(path, ...) for a folder, a FIFO or a device: opening a FIFO to read blocks until
// a writer comes, which froze Studio (found by --monkey, issue 31).
void refuse_special_file(const std::string& path);

// SHA-256 of a file as lower-case hex; throws demea::Error(path, ...) if it cannot be read.
std::string file_sha256(const std::string& path);

}  // namespace demea::studio
