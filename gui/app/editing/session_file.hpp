#pragma once
// Editing sessions as readable JSON: the bundle (path and SHA-256), the edit (latent, free-ED
// transforms, handles, pins, solver), the keyframes and the camera. Written atomically
// (demea/io/atomic_file.hpp), so a crash mid-save leaves the previous file.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "editing/edit_state.hpp"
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

nlohmann::json session_to_json(const EditingSession& session);
// Throws demea::Error(where, ...) naming what is missing or malformed.
EditingSession session_from_json(const nlohmann::json& j, const std::string& where);
// Pose on its own (keyframes use it too).
nlohmann::json pose_to_json(const Pose& pose);
Pose pose_from_json(const nlohmann::json& j, const std::string& where);

void save_session(const std::string& path, const EditingSession& session);  // atomic; throws demea::Error(path, ...)
EditingSession load_session(const std::string& path);                      // throws demea::Error(path, ...)

// SHA-256 of a file as lower-case hex; throws demea::Error(path, ...) if it cannot be read.
std::string file_sha256(const std::string& path);

}  // namespace demea::studio
