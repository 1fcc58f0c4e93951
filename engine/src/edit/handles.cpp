#include "demea/edit/handles.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "demea/core/error.hpp"

namespace demea::edit {

SolverKind parse_solver_kind(const std::string& text) {
  if (text == "learned") return SolverKind::Learned;
  if (text == "ed") return SolverKind::FreeED;
  if (text == "hybrid") return SolverKind::Hybrid;
  throw Error("unknown solver '" + text + "' (expected learned, ed or hybrid)");
}

const char* solver_kind_name(SolverKind kind) {
  switch (kind) {
    case SolverKind::Learned: return "learned";
    case SolverKind::FreeED: return "ed";
    case SolverKind::Hybrid: return "hybrid";
  }
  return "learned";
}

void hold_pins(std::vector<Handle>& handles, const Vertices& current_positions) {
  for (Handle& h : handles) {
    if (!h.pin) continue;
    if (h.node < 0 || h.node >= current_positions.rows())
      throw Error("pinned node " + std::to_string(h.node) + " is out of range (" +
                  std::to_string(current_positions.rows()) + " nodes)");
    h.target = current_positions.row(h.node).transpose();
  }
}

void validate_handles(const std::vector<Handle>& handles, int node_count, const std::string& where) {
  std::set<int> seen;
  for (const Handle& h : handles) {
    if (h.node < 0 || h.node >= node_count)
      throw Error(where, "handle node " + std::to_string(h.node) + " is out of range (the model has " +
                             std::to_string(node_count) + " nodes)");
    if (!seen.insert(h.node).second) throw Error(where, "node " + std::to_string(h.node) + " appears twice");
    if (!h.target.allFinite()) throw Error(where, "the target of node " + std::to_string(h.node) + " is not finite");
  }
}

namespace {

Handle handle_from_entry(const nlohmann::json& e, size_t index, const std::string& where) {
  const std::string entry = "entry " + std::to_string(index);
  if (!e.is_object()) throw Error(where, entry + " is not an object");
  if (!e.contains("node") || !e["node"].is_number_integer())
    throw Error(where, entry + " needs an integer \"node\"");
  Handle h;
  h.node = e["node"].get<int>();
  const bool has_target = e.contains("target");
  h.pin = e.contains("pin") && e["pin"].is_boolean() && e["pin"].get<bool>();
  if (e.contains("pin") && !e["pin"].is_boolean()) throw Error(where, entry + ": \"pin\" must be true or false");
  if (has_target == h.pin)
    throw Error(where, entry + " needs either \"target\": [x, y, z] or \"pin\": true");
  if (has_target) {
    const auto& t = e["target"];
    if (!t.is_array() || t.size() != 3 || !std::all_of(t.begin(), t.end(), [](const auto& v) { return v.is_number(); }))
      throw Error(where, entry + ": \"target\" must be three numbers");
    h.target = Eigen::Vector3d(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
    if (!h.target.allFinite()) throw Error(where, entry + ": the target is not finite");
  }
  return h;
}

}  // namespace

std::vector<Handle> handles_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array()) throw Error(where, "expected a list of {\"node\": i, \"target\": [x, y, z]} or {\"node\": j, \"pin\": true}");
  std::vector<Handle> handles;
  for (size_t i = 0; i < j.size(); ++i) handles.push_back(handle_from_entry(j[i], i, where));
  return handles;
}

std::vector<Handle> load_handles(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw Error(path, "cannot read the handle file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
  return handles_from_json(j, path);
}

nlohmann::json handles_to_json(const std::vector<Handle>& handles) {
  nlohmann::json j = nlohmann::json::array();
  for (const Handle& h : handles) {
    if (h.pin)
      j.push_back({{"node", h.node}, {"pin", true}});
    else
      j.push_back({{"node", h.node}, {"target", {h.target.x(), h.target.y(), h.target.z()}}});
  }
  return j;
}

HandleResidual handle_residual(const std::vector<Handle>& handles, const Vertices& positions) {
  HandleResidual r;
  if (handles.empty()) return r;
  for (const Handle& h : handles) {
    if (h.node < 0 || h.node >= positions.rows()) throw Error("handle node " + std::to_string(h.node) + " is out of range");
    const double d = (positions.row(h.node).transpose() - h.target).norm();
    r.max = std::max(r.max, d);
    r.mean += d;
  }
  r.mean /= static_cast<double>(handles.size());
  return r;
}

}  // namespace demea::edit
