#include "editing/edit_state.hpp"

namespace demea::studio {

EditState::EditState(QObject* parent) : QObject(parent) {}

void EditState::restore(const EditSnapshot& snapshot) {
  if (snapshot == current_) return;
  current_ = snapshot;
  emit changed();
}

void EditState::reset(const std::vector<float>& latent) {
  current_ = EditSnapshot{};
  current_.pose.latent = latent;
  selection_.clear();
  emit changed();
  emit selectionChanged();
}

void EditState::setPose(Pose pose) {
  if (pose == current_.pose) return;
  current_.pose = std::move(pose);
  emit changed();
}

void EditState::setSolver(const SolverSettings& settings) {
  if (settings == current_.solver) return;
  current_.solver = settings;
  emit changed();
}

std::vector<edit::Handle> EditState::constraints() const { return constraintsWith({}); }

std::vector<edit::Handle> EditState::constraintsWith(const std::map<int, Eigen::Vector3d>& dragged) const {
  std::map<int, edit::Handle> by_node;
  for (const auto& [node, position] : current_.pins) by_node[node] = edit::Handle{node, true, position};
  for (const auto& [node, target] : current_.handles) by_node[node] = edit::target_handle(node, target);
  for (const auto& [node, target] : dragged) by_node[node] = edit::target_handle(node, target);
  std::vector<edit::Handle> handles;
  handles.reserve(by_node.size());
  for (const auto& entry : by_node) handles.push_back(entry.second);
  return handles;
}

void EditState::setHandleTargets(const std::map<int, Eigen::Vector3d>& targets) {
  if (targets.empty()) return;
  for (const auto& [node, target] : targets) {
    current_.pins.erase(node);
    current_.handles[node] = target;
  }
  emit changed();
}

void EditState::clearHandles() {
  if (current_.handles.empty()) return;
  current_.handles.clear();
  emit changed();
}

void EditState::pinSelected(const Vertices& node_positions) {
  bool any = false;
  for (int node : selection_) {
    if (node < 0 || node >= node_positions.rows()) continue;
    current_.handles.erase(node);
    current_.pins[node] = node_positions.row(node).transpose();
    any = true;
  }
  if (any) emit changed();
}

void EditState::unpinSelected() {
  bool any = false;
  for (int node : selection_) any |= current_.pins.erase(node) > 0;
  if (any) emit changed();
}

void EditState::select(const std::vector<int>& nodes, SelectionMode mode) {
  std::set<int> next = mode == SelectionMode::Add ? selection_ : std::set<int>{};
  next.insert(nodes.begin(), nodes.end());
  if (next == selection_) return;
  selection_ = std::move(next);
  emit selectionChanged();
}

void EditState::toggleSelected(int node) {
  if (!selection_.erase(node)) selection_.insert(node);
  emit selectionChanged();
}

void EditState::clearSelection() {
  if (selection_.empty()) return;
  selection_.clear();
  emit selectionChanged();
}

}  // namespace demea::studio
