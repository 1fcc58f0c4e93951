#pragma once
// Priority queue of edge collapses with lazy invalidation: each entry remembers the versions of
// its two endpoints, and touching a vertex (new quadric, new position, removal) makes every older
// entry on it stale. Collapses that fail a topology or geometry check are parked per vertex until
// that vertex's neighbourhood changes (or the caller relaxes its checks and releases them all).
#include <Eigen/Core>
#include <algorithm>
#include <functional>
#include <queue>
#include <set>
#include <utility>
#include <vector>

namespace demea::detail {

struct CollapseCandidate {
  double priority = 0.0;
  int a = 0, b = 0;  // a < b
  unsigned version_a = 0, version_b = 0;
  int kept = 0;                                      // endpoint that survives
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // where it ends up

  // Total order: priority, then vertex ids, so runs are deterministic.
  bool operator>(const CollapseCandidate& other) const {
    if (priority != other.priority) return priority > other.priority;
    if (a != other.a) return a > other.a;
    return b > other.b;
  }
};

class CollapseQueue {
 public:
  using Edge = std::pair<int, int>;

  explicit CollapseQueue(int num_vertices)
      : versions_(static_cast<size_t>(num_vertices), 0),
        blocked_at_(static_cast<size_t>(num_vertices)) {}

  unsigned version(int v) const { return versions_[static_cast<size_t>(v)]; }
  void touch(int v) { ++versions_[static_cast<size_t>(v)]; }

  void push(CollapseCandidate candidate) {
    candidate.version_a = version(candidate.a);
    candidate.version_b = version(candidate.b);
    heap_.push(candidate);
  }

  // Next entry whose endpoints are untouched since it was pushed; false when none is left.
  bool pop(CollapseCandidate& out) {
    while (!heap_.empty()) {
      out = heap_.top();
      heap_.pop();
      if (out.version_a == version(out.a) && out.version_b == version(out.b)) return true;
    }
    return false;
  }

  void block(int a, int b) {
    if (!blocked_.insert({a, b}).second) return;
    blocked_at_[static_cast<size_t>(a)].push_back({a, b});
    blocked_at_[static_cast<size_t>(b)].push_back({a, b});
  }

  // Parked edges on v, for the caller to evaluate again.
  void release(int v, std::vector<Edge>& out) {
    for (const Edge& e : blocked_at_[static_cast<size_t>(v)])
      if (blocked_.erase(e) > 0) out.push_back(e);
    blocked_at_[static_cast<size_t>(v)].clear();
  }

  // Every parked edge, in increasing order.
  std::vector<Edge> release_all() {
    std::vector<Edge> out(blocked_.begin(), blocked_.end());
    blocked_.clear();
    for (std::vector<Edge>& list : blocked_at_) list.clear();
    return out;
  }

  bool has_blocked() const { return !blocked_.empty(); }

 private:
  std::vector<unsigned> versions_;
  std::priority_queue<CollapseCandidate, std::vector<CollapseCandidate>,
                      std::greater<CollapseCandidate>>
      heap_;
  std::set<Edge> blocked_;
  std::vector<std::vector<Edge>> blocked_at_;
};

// After a collapse that kept `kept`: releases the edges parked on `released_at` (whose
// neighbourhoods changed), re-pushes those still on the surface through push(a, b), then pushes the
// kept vertex's new 1-ring `around_kept`. Topology needs alive(v) and faces_on_edge(a, b).
template <class Topology, class Push>
void requeue_after_collapse(CollapseQueue& queue, const Topology& topology, int kept,
                            const std::vector<int>& released_at, const std::vector<int>& around_kept,
                            Push push) {
  std::vector<CollapseQueue::Edge> released;
  for (int v : released_at) queue.release(v, released);
  for (const CollapseQueue::Edge& e : released) {
    const bool re_pushed_below = e.first == kept || e.second == kept;
    if (!re_pushed_below && topology.alive(e.first) && topology.alive(e.second) &&
        topology.faces_on_edge(e.first, e.second) > 0)
      push(e.first, e.second);
  }
  for (int w : around_kept) push(std::min(w, kept), std::max(w, kept));
}

}  // namespace demea::detail
