#include "demea/template/spirals.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "demea/core/error.hpp"

namespace demea {
namespace {

// Per-vertex neighbour lists in compressed rows: neighbours of v are
// order[offsets[v] .. offsets[v + 1]). For a vertex with a single consistently wound fan the
// order is the fan's CCW order (around the normal given by the face winding); otherwise it is
// increasing index and `has_fan[v]` is false.
struct VertexRings {
  std::vector<int> offsets;
  std::vector<int> order;
  std::vector<char> has_fan;

  int valence(int v) const { return offsets[v + 1] - offsets[v]; }
  const int* begin(int v) const { return order.data() + offsets[v]; }
  const int* end(int v) const { return order.data() + offsets[v + 1]; }
};

// Corner (v, b, c) of a CCW face: around v, neighbour b is followed by neighbour c.
struct FanStep {
  int from;
  int to;
  bool operator<(const FanStep& other) const {
    return from != other.from ? from < other.from : to < other.to;
  }
};

std::vector<std::vector<int>> sorted_neighbour_sets(const TriMesh& mesh) {
  std::vector<std::vector<int>> neighbours(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int corner = 0; corner < 3; ++corner) {
      const int a = mesh.F(f, corner);
      const int b = mesh.F(f, (corner + 1) % 3);
      if (a == b) continue;
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return neighbours;
}

std::vector<std::vector<FanStep>> fan_steps_per_vertex(const TriMesh& mesh) {
  std::vector<std::vector<FanStep>> steps(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    if (a == b || b == c || c == a) continue;
    steps[a].push_back({b, c});
    steps[b].push_back({c, a});
    steps[c].push_back({a, b});
  }
  return steps;
}

// Walks the fan of one vertex. Returns false (no fan) when an edge at the vertex has more than two
// faces or inconsistent winding, when the faces form several fans, or when they miss a neighbour
// (which a degenerate face can cause). A closed fan starts at its smallest neighbour; an open one
// at its boundary edge, so the walk covers every neighbour.
bool ordered_fan(std::vector<FanStep> steps, const std::vector<int>& neighbours,
                 std::vector<int>& fan) {
  fan.clear();
  if (steps.empty()) return false;
  std::sort(steps.begin(), steps.end());
  std::vector<int> targets;
  targets.reserve(steps.size());
  for (size_t i = 0; i < steps.size(); ++i) {
    if (i > 0 && steps[i].from == steps[i - 1].from) return false;
    targets.push_back(steps[i].to);
  }
  std::sort(targets.begin(), targets.end());
  if (std::adjacent_find(targets.begin(), targets.end()) != targets.end()) return false;

  int start = neighbours.front();
  for (const FanStep& step : steps) {
    if (!std::binary_search(targets.begin(), targets.end(), step.from)) {
      start = step.from;  // the one neighbour no face step leads to: the open fan's first edge
      break;
    }
  }
  const auto next_of = [&](int from) {
    const auto it = std::lower_bound(steps.begin(), steps.end(), FanStep{from, -1});
    return (it != steps.end() && it->from == from) ? it->to : -1;
  };
  int current = start;
  size_t taken = 0;
  while (true) {
    fan.push_back(current);
    const int next = next_of(current);
    if (next < 0 || next == start) break;
    if (++taken > steps.size()) return false;
    current = next;
  }
  std::vector<int> covered = fan;
  std::sort(covered.begin(), covered.end());
  return covered == neighbours;
}

VertexRings vertex_rings(const TriMesh& mesh) {
  const int n = mesh.num_vertices();
  const std::vector<std::vector<int>> neighbours = sorted_neighbour_sets(mesh);
  const std::vector<std::vector<FanStep>> steps = fan_steps_per_vertex(mesh);
  VertexRings rings;
  rings.offsets.assign(n + 1, 0);
  rings.has_fan.assign(n, 0);
  std::vector<int> fan;
  for (int v = 0; v < n; ++v) {
    if (!neighbours[v].empty() && ordered_fan(steps[v], neighbours[v], fan)) {
      rings.has_fan[v] = 1;
      rings.order.insert(rings.order.end(), fan.begin(), fan.end());
    } else {
      rings.order.insert(rings.order.end(), neighbours[v].begin(), neighbours[v].end());
    }
    rings.offsets[v + 1] = static_cast<int>(rings.order.size());
  }
  return rings;
}

// Builds one undilated spiral of up to `needed` entries. `mark_[u] == centre` means u is already
// in this spiral; the array is shared between centres so it never needs clearing.
class SpiralWalker {
 public:
  explicit SpiralWalker(const VertexRings& rings) : rings_(rings), mark_(rings.has_fan.size(), -1) {}

  // The 1-ring is the centre's own neighbour list (its fan, or increasing index without one).
  const std::vector<int>& walk(int centre, size_t needed) {
    sequence_.assign(1, centre);
    mark_[centre] = centre;
    ring_.assign(rings_.begin(centre), rings_.end(centre));
    for (const int u : ring_) mark_[u] = centre;
    sequence_.insert(sequence_.end(), ring_.begin(), ring_.end());
    const bool rotational = rings_.has_fan[centre] != 0;
    while (sequence_.size() < needed && !ring_.empty()) {
      next_ring_.clear();
      if (rotational) {
        grow_rotational(centre);
      } else {
        grow_by_index(centre);
      }
      sequence_.insert(sequence_.end(), next_ring_.begin(), next_ring_.end());
      ring_.swap(next_ring_);
    }
    if (sequence_.size() > needed) sequence_.resize(needed);
    return sequence_;
  }

 private:
  bool seen(int u, int centre) const { return mark_[u] == centre; }

  // For each vertex of the current ring in order, goes once around its neighbour list starting just
  // after the end of its first run of already-seen neighbours; on a fan that is the side facing
  // away from the centre, so the new ring continues in the centre's rotational sense.
  void grow_rotational(int centre) {
    for (const int u : ring_) {
      const int* around = rings_.begin(u);
      const int count = rings_.valence(u);
      int first = -1;
      for (int i = 0; i < count && first < 0; ++i) {
        if (seen(around[i], centre) && !seen(around[(i + 1) % count], centre)) first = i + 1;
      }
      if (first < 0) continue;
      for (int j = 0; j < count; ++j) {
        const int w = around[(first + j) % count];
        if (seen(w, centre)) continue;
        mark_[w] = centre;
        next_ring_.push_back(w);
      }
    }
  }

  // Fallback for a centre without a single fan: each ring in increasing index order.
  void grow_by_index(int centre) {
    for (const int u : ring_) {
      for (const int* w = rings_.begin(u); w != rings_.end(u); ++w) {
        if (seen(*w, centre)) continue;
        mark_[*w] = centre;
        next_ring_.push_back(*w);
      }
    }
    std::sort(next_ring_.begin(), next_ring_.end());
  }

  const VertexRings& rings_;
  std::vector<int> mark_;
  std::vector<int> sequence_;
  std::vector<int> ring_;
  std::vector<int> next_ring_;
};

}  // namespace

int default_spiral_length(const TriMesh& mesh) {
  const int n = mesh.num_vertices();
  if (n == 0) return 1;
  // Vertices in no face (loose vertices, seam duplicates) would only shorten every spiral.
  long long valence_sum = 0, connected = 0;
  for (const auto& list : sorted_neighbour_sets(mesh)) {
    valence_sum += static_cast<long long>(list.size());
    connected += list.empty() ? 0 : 1;
  }
  if (connected == 0) return 1;
  const long long mean_valence_ceil = (valence_sum + connected - 1) / connected;
  return static_cast<int>(std::min<long long>(1 + mean_valence_ceil + 2, n + 1LL));
}

Spirals compute_spirals(const TriMesh& mesh, int length, int dilation) {
  // A coarse level may have lost every triangle of a part, or all of them: its vertices then get
  // spirals of themselves and padding.
  if (mesh.num_faces() > 0) validate_mesh(mesh, "spirals");
  if (length < 1) throw Error("spirals", "spiral length must be at least 1, got " + std::to_string(length));
  if (dilation < 1) throw Error("spirals", "dilation must be at least 1, got " + std::to_string(dilation));
  const int n = mesh.num_vertices();
  const VertexRings rings = vertex_rings(mesh);
  const size_t needed = static_cast<size_t>(length - 1) * static_cast<size_t>(dilation) + 1;
  SpiralWalker walker(rings);
  Spirals spirals(n, length);
  for (int v = 0; v < n; ++v) {
    const std::vector<int>& sequence = walker.walk(v, needed);
    for (int s = 0; s < length; ++s) {
      const size_t source = static_cast<size_t>(s) * static_cast<size_t>(dilation);
      spirals(v, s) = source < sequence.size() ? sequence[source] : n;
    }
  }
  return spirals;
}

}  // namespace demea
