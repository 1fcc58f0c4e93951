#include "editing/session_file.hpp"

#include <QCryptographicHash>
#include <QFile>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"

namespace demea::studio {

namespace {

using nlohmann::json;

// A number a session can hold: JSON has no infinity (a saved one would read back as null).
bool finite_number(const json& j) { return j.is_number() && std::isfinite(j.get<double>()); }

json vector3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3d read_vector3(const json& j, const std::string& where, const std::string& what) {
  if (!j.is_array() || j.size() != 3 || !finite_number(j[0]) || !finite_number(j[1]) || !finite_number(j[2]))
    throw Error(where, what + " must be a list of three finite numbers");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

// j[name] when present, `fallback` when absent; a value of the wrong kind is an error naming it.
template <typename T>
T optional_field(const json& j, const char* name, T fallback, const std::string& where) {
  if (!j.is_object() || !j.contains(name)) return fallback;
  try {
    return j.at(name).get<T>();
  } catch (const json::exception&) {
    throw Error(where, std::string("\"") + name + "\" has the wrong type");
  }
}

const json& field(const json& j, const char* name, const std::string& where) {
  if (!j.is_object() || !j.contains(name)) throw Error(where, std::string("missing \"") + name + "\"");
  return j.at(name);
}

json node_map_to_json(const std::map<int, Eigen::Vector3d>& nodes, const char* position_name) {
  json list = json::array();
  for (const auto& [node, position] : nodes) list.push_back({{"node", node}, {position_name, vector3(position)}});
  return list;
}

std::map<int, Eigen::Vector3d> node_map_from_json(const json& j, const char* position_name, const std::string& where) {
  if (!j.is_array()) throw Error(where, "must be a list");
  std::map<int, Eigen::Vector3d> nodes;
  for (size_t k = 0; k < j.size(); ++k) {
    const std::string entry = where + " entry " + std::to_string(k);
    const json& node = field(j[k], "node", entry);
    if (!node.is_number_integer() || node.get<double>() < 0 || node.get<double>() > std::numeric_limits<int>::max())
      throw Error(entry, "\"node\" must be a non-negative integer");
    nodes[node.get<int>()] = read_vector3(field(j[k], position_name, entry), entry, position_name);
  }
  return nodes;
}

}  // namespace

void refuse_special_file(const std::string& path) {
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error))
    throw Error(path, "is not a regular file (a folder, a FIFO or a device)");
}

json pose_to_json(const Pose& pose) {
  json j = {{"latent", pose.latent}};
  if (pose.ed) {
    json linear = json::array(), translation = json::array();
    for (int l = 0; l < pose.ed->num_nodes(); ++l) {
      json a = json::array();
      for (int k = 0; k < 9; ++k) a.push_back(pose.ed->linear(l, k));
      linear.push_back(a);
      translation.push_back(json::array({pose.ed->translation(l, 0), pose.ed->translation(l, 1), pose.ed->translation(l, 2)}));
    }
    j["free_ed"] = {{"linear", linear}, {"translation", translation}};
  } else {
    j["free_ed"] = nullptr;
  }
  return j;
}

Pose pose_from_json(const json& j, const std::string& where) {
  Pose pose;
  const json& latent = field(j, "latent", where);
  if (!latent.is_array()) throw Error(where, "\"latent\" must be a list of numbers");
  for (const json& value : latent) {
    if (!finite_number(value) || std::abs(value.get<double>()) > std::numeric_limits<float>::max())
      throw Error(where, "\"latent\" must be a list of finite numbers");
    pose.latent.push_back(value.get<float>());
  }
  if (j.contains("free_ed") && !j.at("free_ed").is_null()) {
    const std::string ed_where = where + " free_ed";
    const json& linear = field(j.at("free_ed"), "linear", ed_where);
    const json& translation = field(j.at("free_ed"), "translation", ed_where);
    if (!linear.is_array() || !translation.is_array() || linear.size() != translation.size())
      throw Error(ed_where, "\"linear\" and \"translation\" must be lists of the same length");
    edit::NodeTransforms ed = edit::NodeTransforms::identity(static_cast<int>(linear.size()));
    for (size_t l = 0; l < linear.size(); ++l) {
      if (!linear[l].is_array() || linear[l].size() != 9) throw Error(ed_where, "each \"linear\" entry must hold 9 numbers");
      for (int k = 0; k < 9; ++k) {
        if (!finite_number(linear[l][static_cast<size_t>(k)]))
          throw Error(ed_where, "each \"linear\" entry must hold 9 finite numbers");
        ed.linear(static_cast<Eigen::Index>(l), k) = linear[l][static_cast<size_t>(k)].get<double>();
      }
      ed.translation.row(static_cast<Eigen::Index>(l)) = read_vector3(translation[l], ed_where, "translation").transpose();
    }
    pose.ed = std::move(ed);
  }
  return pose;
}

json snapshot_to_json(const EditSnapshot& snapshot) {
  json j;
  j["pose"] = pose_to_json(snapshot.pose);
  j["handles"] = node_map_to_json(snapshot.handles, "target");
  j["pins"] = node_map_to_json(snapshot.pins, "position");
  j["solver"] = {{"kind", edit::solver_kind_name(snapshot.solver.kind)}, {"prior_weight", snapshot.solver.prior_weight}};
  if (snapshot.solver.mirror) j["solver"]["mirror"] = edit::mirror_choice_name(*snapshot.solver.mirror);
  return j;
}

json keyframes_to_json(const std::vector<Keyframe>& keys) {
  json keyframes = json::array();
  for (const Keyframe& key : keys) {
    json k = pose_to_json(key.pose);
    k["time"] = key.time;
    keyframes.push_back(k);
  }
  return keyframes;
}

json session_to_json(const EditingSession& session) {
  json j = snapshot_to_json(session.edit);
  j["format"] = kSessionFormat;
  j["version"] = kSessionVersion;
  j["bundle"] = {{"path", session.bundle_path}, {"sha256", session.bundle_sha256}};
  j["keyframes"] = keyframes_to_json(session.keyframes);
  if (session.camera)
    j["camera"] = {{"position", vector3(session.camera->position)},
                   {"focal_point", vector3(session.camera->focal_point)},
                   {"view_up", vector3(session.camera->view_up)},
                   {"view_angle", session.camera->view_angle}};
  else
    j["camera"] = nullptr;
  return j;
}

EditSnapshot snapshot_from_json(const json& j, const std::string& where) {
  EditSnapshot snapshot;
  snapshot.pose = pose_from_json(field(j, "pose", where), where + " pose");
  snapshot.handles = node_map_from_json(field(j, "handles", where), "target", where + " handles");
  snapshot.pins = node_map_from_json(field(j, "pins", where), "position", where + " pins");
  const json& solver = field(j, "solver", where);
  if (!field(solver, "kind", where + " solver").is_string()) throw Error(where, "\"solver\".\"kind\" must be text");
  try {
    snapshot.solver.kind = edit::parse_solver_kind(solver.at("kind").get<std::string>());
  } catch (const Error& e) {
    throw Error(where, e.what());
  }
  if (solver.contains("prior_weight")) {
    if (!solver.at("prior_weight").is_number() || solver.at("prior_weight").get<double>() < 0)
      throw Error(where, "\"solver\".\"prior_weight\" must be a number >= 0");
    snapshot.solver.prior_weight = solver.at("prior_weight").get<double>();
  }
  if (solver.contains("mirror")) {
    if (!solver.at("mirror").is_string()) throw Error(where, "\"solver\".\"mirror\" must be auto, x, y or z");
    try {
      snapshot.solver.mirror = edit::parse_mirror_choice(solver.at("mirror").get<std::string>());
    } catch (const Error& e) {
      throw Error(where, e.what());
    }
  }
  return snapshot;
}

std::vector<Keyframe> keyframes_from_json(const json& keys, const std::string& where) {
  if (!keys.is_array()) throw Error(where, "\"keyframes\" must be a list");
  std::vector<Keyframe> keyframes;
  for (size_t k = 0; k < keys.size(); ++k) {
    const std::string entry = where + " keyframe " + std::to_string(k);
    Keyframe key;
    key.pose = pose_from_json(keys[k], entry);
    if (!field(keys[k], "time", entry).is_number()) throw Error(entry, "\"time\" must be a number");
    key.time = keys[k].at("time").get<double>();
    keyframes.push_back(std::move(key));
  }
  return keyframes;
}

json history_to_json(const EditHistory& history) {
  // Snapshots are stored once each: a step's "after" is nearly always the next step's "before".
  json snapshots = json::array(), steps = json::array();
  std::optional<EditSnapshot> last;
  const auto snapshot_index = [&](const EditSnapshot& s) {
    if (!last || *last != s) {
      snapshots.push_back(snapshot_to_json(s));
      last = s;
    }
    return snapshots.size() - 1;
  };
  for (const HistoryStep& step : history.steps) {
    json entry = {{"text", step.text}};
    if (step.keyframes) {
      entry["keyframes_before"] = keyframes_to_json(step.keys_before);
      entry["keyframes_after"] = keyframes_to_json(step.keys_after);
    } else {
      entry["before"] = snapshot_index(step.edit_before);
      entry["after"] = snapshot_index(step.edit_after);
    }
    steps.push_back(entry);
  }
  return {{"snapshots", snapshots}, {"steps", steps}, {"index", history.index}};
}

EditHistory history_from_json(const json& j, const std::string& where) {
  const std::string at = where + " history";
  const json& snapshots = field(j, "snapshots", at);
  const json& steps = field(j, "steps", at);
  if (!snapshots.is_array() || !steps.is_array()) throw Error(at, "\"snapshots\" and \"steps\" must be lists");
  std::vector<EditSnapshot> states;
  for (size_t k = 0; k < snapshots.size(); ++k) states.push_back(snapshot_from_json(snapshots[k], at + " snapshot " + std::to_string(k)));
  const auto state = [&](const json& entry, const char* name, const std::string& step_at) {
    const json& index = field(entry, name, step_at);
    if (!index.is_number_unsigned() || index.get<double>() >= static_cast<double>(states.size()))
      throw Error(step_at, std::string("\"") + name + "\" must name one of the snapshots");
    return states[index.get<size_t>()];
  };
  EditHistory history;
  for (size_t k = 0; k < steps.size(); ++k) {
    const std::string step_at = at + " step " + std::to_string(k);
    HistoryStep step;
    step.text = optional_field(steps[k], "text", std::string(), step_at);
    step.keyframes = steps[k].is_object() && steps[k].contains("keyframes_before");
    if (step.keyframes) {
      step.keys_before = keyframes_from_json(steps[k].at("keyframes_before"), step_at);
      step.keys_after = keyframes_from_json(field(steps[k], "keyframes_after", step_at), step_at);
    } else {
      step.edit_before = state(steps[k], "before", step_at);
      step.edit_after = state(steps[k], "after", step_at);
    }
    history.steps.push_back(std::move(step));
  }
  const json& index = field(j, "index", at);
  if (!index.is_number_integer() || index.get<double>() < 0 || index.get<double>() > static_cast<double>(history.steps.size()))
    throw Error(at, "\"index\" must be a step count between 0 and the number of steps");
  history.index = index.get<int>();
  return history;
}

EditingSession session_from_json(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("format") || j.at("format") != kSessionFormat)
    throw Error(where, std::string("is not a DEMEA Studio session (no \"format\": \"") + kSessionFormat + "\")");
  if (j.contains("version") && !j.at("version").is_number_integer())
    throw Error(where, "\"version\" must be an integer");
  // Compared as a double: converting an out-of-range number to int is undefined behaviour.
  if (optional_field(j, "version", 0.0, where) > kSessionVersion)
    throw Error(where, "was written by a newer DEMEA Studio (session version " + j.at("version").dump() + ")");
  EditingSession session;
  const json& bundle = field(j, "bundle", where);
  if (!field(bundle, "path", where + " bundle").is_string()) throw Error(where, "\"bundle\".\"path\" must be text");
  session.bundle_path = bundle.at("path").get<std::string>();
  session.bundle_sha256 = optional_field(bundle, "sha256", std::string(), where + " bundle");
  session.edit = snapshot_from_json(j, where);
  if (j.contains("keyframes")) session.keyframes = keyframes_from_json(j.at("keyframes"), where);
  if (j.contains("camera") && !j.at("camera").is_null()) {
    const json& c = j.at("camera");
    CameraState camera;
    camera.position = read_vector3(field(c, "position", where), where, "camera position");
    camera.focal_point = read_vector3(field(c, "focal_point", where), where, "camera focal_point");
    camera.view_up = read_vector3(field(c, "view_up", where), where, "camera view_up");
    camera.view_angle = optional_field(c, "view_angle", 30.0, where + " camera");
    session.camera = camera;
  }
  return session;
}

void save_session(const std::string& path, const EditingSession& session) {
  const std::string text = session_to_json(session).dump(2) + "\n";
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

EditingSession load_session(const std::string& path) {
  refuse_special_file(path);
  std::ifstream in(path);
  if (!in) throw Error(path, "cannot be read");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(path, std::string("is not JSON: ") + e.what());
  }
  return session_from_json(j, path);
}

std::string file_sha256(const std::string& path) {
  refuse_special_file(path);
  QFile file(QString::fromStdString(path));
  if (!file.open(QIODevice::ReadOnly)) throw Error(path, "cannot be read");
  QCryptographicHash hash(QCryptographicHash::Sha256);
  if (!hash.addData(&file)) throw Error(path, "cannot be read");
  return hash.result().toHex().toStdString();
}

}  // namespace demea::studio
