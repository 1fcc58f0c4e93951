// Spiral neighbourhoods: rings, rotational order from the face winding, boundary fans, components,
// non-manifold fallback, padding and dilation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "demea/core/error.hpp"
#include "demea/template/spirals.hpp"
#include "test_meshes.hpp"

namespace {

using demea::Spirals;
using demea::TriMesh;
namespace tm = demea::testing;

std::vector<std::set<int>> neighbour_sets(const TriMesh& mesh) {
  std::vector<std::set<int>> sets(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      sets[a].insert(b);
      sets[b].insert(a);
    }
  }
  return sets;
}

// Breadth-first distance of every vertex from `source` (-1: other component).
std::vector<int> graph_distances(const std::vector<std::set<int>>& neighbours, int source) {
  std::vector<int> distance(neighbours.size(), -1);
  std::vector<int> frontier = {source};
  distance[source] = 0;
  for (int depth = 1; !frontier.empty(); ++depth) {
    std::vector<int> next;
    for (const int u : frontier)
      for (const int w : neighbours[u])
        if (distance[w] < 0) {
          distance[w] = depth;
          next.push_back(w);
        }
    frontier.swap(next);
  }
  return distance;
}

bool share_a_face(const TriMesh& mesh, int a, int b, int c) {
  const std::set<int> wanted = {a, b, c};
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (std::set<int>{mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)} == wanted) return true;
  return false;
}

// Vertices whose 1-ring is a closed cycle (every incident edge has two faces).
std::vector<bool> interior_vertices(const TriMesh& mesh) {
  std::vector<std::set<int>> faces_of(mesh.num_vertices());
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) faces_of[mesh.F(f, k)].insert(f);
  const auto neighbours = neighbour_sets(mesh);
  std::vector<bool> interior(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    interior[v] = !faces_of[v].empty() && faces_of[v].size() == neighbours[v].size();
  return interior;
}

int max_valence(const TriMesh& mesh) {
  size_t most = 0;
  for (const auto& set : neighbour_sets(mesh)) most = std::max(most, set.size());
  return static_cast<int>(most);
}

Eigen::Vector3d position(const TriMesh& mesh, int v) { return mesh.V.row(v).transpose(); }

// The structural contract every spiral must satisfy on any mesh.
void expect_valid_spirals(const TriMesh& mesh, const Spirals& spirals, int length) {
  const int n = mesh.num_vertices();
  ASSERT_EQ(spirals.rows(), n);
  ASSERT_EQ(spirals.cols(), length);
  for (int v = 0; v < n; ++v) {
    EXPECT_EQ(spirals(v, 0), v);
    std::set<int> seen;
    bool padding_started = false;
    for (int s = 0; s < length; ++s) {
      const int entry = spirals(v, s);
      ASSERT_GE(entry, 0);
      ASSERT_LE(entry, n);
      if (entry == n) {
        padding_started = true;
        continue;
      }
      EXPECT_FALSE(padding_started) << "vertex " << v << ": a real entry after padding";
      EXPECT_TRUE(seen.insert(entry).second) << "vertex " << v << ": repeated entry " << entry;
    }
  }
}

TEST(Spirals, ValidOnEveryKindOfTestMesh) {
  for (const TriMesh& mesh : {tm::lumpy_sphere(2), tm::grid(5, 4), tm::two_components(),
                              tm::body_like(500)}) {
    for (const int length : {demea::default_spiral_length(mesh), 20}) {
      for (const int dilation : {1, 2}) {
        SCOPED_TRACE(testing::Message() << mesh.num_vertices() << " vertices, length " << length
                                        << ", dilation " << dilation);
        expect_valid_spirals(mesh, demea::compute_spirals(mesh, length, dilation), length);
      }
    }
  }
}

TEST(Spirals, OneRingComesRightAfterTheCentre) {
  for (const TriMesh& mesh : {tm::icosphere(2), tm::grid(4, 3), tm::body_like(300)}) {
    const auto neighbours = neighbour_sets(mesh);
    const Spirals spirals = demea::compute_spirals(mesh, 1 + max_valence(mesh));
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const int valence = static_cast<int>(neighbours[v].size());
      const std::set<int> one_ring(spirals.row(v).data() + 1, spirals.row(v).data() + 1 + valence);
      EXPECT_EQ(one_ring, neighbours[v]) << "vertex " << v;
    }
  }
}

TEST(Spirals, RingsAreOrderedByGraphDistance) {
  const TriMesh mesh = tm::lumpy_sphere(2);
  const auto neighbours = neighbour_sets(mesh);
  const Spirals spirals = demea::compute_spirals(mesh, 40);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const std::vector<int> distance = graph_distances(neighbours, v);
    for (int s = 1; s < spirals.cols(); ++s)
      EXPECT_LE(distance[spirals(v, s - 1)], distance[spirals(v, s)]) << "vertex " << v;
  }
}

TEST(Spirals, ConsecutiveOneRingEntriesShareAFaceWithTheCentre) {
  for (const TriMesh& mesh : {tm::icosphere(1), tm::grid(4, 4)}) {
    const auto neighbours = neighbour_sets(mesh);
    const std::vector<bool> interior = interior_vertices(mesh);
    const Spirals spirals = demea::compute_spirals(mesh, 1 + max_valence(mesh));
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const int valence = static_cast<int>(neighbours[v].size());
      // A closed fan also closes from its last entry back to its first; an open one does not.
      const int pairs = interior[v] ? valence : valence - 1;
      for (int j = 0; j < pairs; ++j) {
        const int a = spirals(v, 1 + j), b = spirals(v, 1 + (j + 1) % valence);
        EXPECT_TRUE(share_a_face(mesh, v, a, b)) << "vertex " << v << ": " << a << ", " << b;
      }
    }
  }
}

TEST(Spirals, OneRingTurnsCounterClockwiseAsTheFacesDo) {
  const TriMesh mesh = tm::grid(4, 4);  // CCW seen from +z
  TriMesh flipped = mesh;
  flipped.F.col(1).swap(flipped.F.col(2));
  const auto neighbours = neighbour_sets(mesh);
  const Spirals spirals = demea::compute_spirals(mesh, 1 + max_valence(mesh));
  const Spirals flipped_spirals = demea::compute_spirals(flipped, 1 + max_valence(mesh));
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const int valence = static_cast<int>(neighbours[v].size());
    const Eigen::Vector3d centre = position(mesh, v);
    for (int j = 0; j + 1 < valence; ++j) {
      const Eigen::Vector3d a = position(mesh, spirals(v, 1 + j)) - centre;
      const Eigen::Vector3d b = position(mesh, spirals(v, 2 + j)) - centre;
      EXPECT_GT(a.cross(b).z(), 0.0) << "vertex " << v;
      const Eigen::Vector3d fa = position(mesh, flipped_spirals(v, 1 + j)) - centre;
      const Eigen::Vector3d fb = position(mesh, flipped_spirals(v, 2 + j)) - centre;
      EXPECT_LT(fa.cross(fb).z(), 0.0) << "flipped, vertex " << v;
    }
  }
}

TEST(Spirals, OneRingTurnsAroundTheOutwardNormalOnAClosedSurface) {
  const TriMesh mesh = tm::icosphere(2);  // outward oriented, centred at the origin
  const Spirals spirals = demea::compute_spirals(mesh, 1 + max_valence(mesh));
  const auto neighbours = neighbour_sets(mesh);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const int valence = static_cast<int>(neighbours[v].size());
    const Eigen::Vector3d centre = position(mesh, v);
    for (int j = 0; j < valence; ++j) {
      const Eigen::Vector3d a = position(mesh, spirals(v, 1 + j)) - centre;
      const Eigen::Vector3d b = position(mesh, spirals(v, 1 + (j + 1) % valence)) - centre;
      EXPECT_GT(a.cross(b).dot(centre), 0.0) << "vertex " << v;
    }
  }
}

TEST(Spirals, ClosedOneRingStartsAtTheSmallestNeighbour) {
  const TriMesh mesh = tm::icosphere(1);
  const auto neighbours = neighbour_sets(mesh);
  const Spirals spirals = demea::compute_spirals(mesh, 3);
  for (int v = 0; v < mesh.num_vertices(); ++v) EXPECT_EQ(spirals(v, 1), *neighbours[v].begin());
}

// Signed angle from a to b around +z.
double turn(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).z(), a.dot(b));
}

TEST(Spirals, SecondRingContinuesInTheSameRotationalSense) {
  const TriMesh mesh = tm::grid(8, 8);
  const auto neighbours = neighbour_sets(mesh);
  const Spirals spirals = demea::compute_spirals(mesh, 1 + 6 + 12);
  const double pi = std::acos(-1.0);
  for (int j = 2; j <= 6; ++j) {
    for (int i = 2; i <= 6; ++i) {
      const int v = j * 9 + i;  // two rings away from the boundary
      const std::vector<int> distance = graph_distances(neighbours, v);
      const Eigen::Vector3d centre = position(mesh, v);
      double total_turn = 0;
      for (int s = 7; s < 19; ++s) {
        EXPECT_EQ(distance[spirals(v, s)], 2) << "vertex " << v;
        const Eigen::Vector3d a = position(mesh, spirals(v, s)) - centre;
        const Eigen::Vector3d b = position(mesh, spirals(v, s == 18 ? 7 : s + 1)) - centre;
        EXPECT_GE(turn(a, b), 0.0) << "vertex " << v << " entry " << s;
        total_turn += turn(a, b);
      }
      EXPECT_NEAR(total_turn, 2 * pi, 1e-9) << "vertex " << v;  // exactly one CCW turn
    }
  }
}

TEST(Spirals, BoundaryVerticesGetEveryNeighbourInFanOrder) {
  const int nx = 3, ny = 3;
  const TriMesh mesh = tm::grid(nx, ny);
  const Spirals spirals = demea::compute_spirals(mesh, 1 + max_valence(mesh));
  // Corner (0, 0): faces (0, 1, 5) and (0, 5, 4) give the fan 1, 5, 4 from the boundary edge 0-1.
  EXPECT_EQ(spirals(0, 1), 1);
  EXPECT_EQ(spirals(0, 2), 5);
  EXPECT_EQ(spirals(0, 3), 4);
  // Its 2-ring continues counter-clockwise from the +x boundary to the +y boundary.
  const Spirals two_rings = demea::compute_spirals(mesh, 9);
  EXPECT_EQ(two_rings.row(0), (Eigen::RowVectorXi(9) << 0, 1, 5, 4, 2, 6, 10, 9, 8).finished());
  // Corner (nx, 0) = 3 has the single face (2, 3, 7): fan 7, 2.
  EXPECT_EQ(spirals(3, 1), 7);
  EXPECT_EQ(spirals(3, 2), 2);
  // Every boundary vertex lists each of its neighbours exactly once right after itself.
  const auto neighbours = neighbour_sets(mesh);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const int valence = static_cast<int>(neighbours[v].size());
    const std::set<int> one_ring(spirals.row(v).data() + 1, spirals.row(v).data() + 1 + valence);
    EXPECT_EQ(one_ring, neighbours[v]);
  }
}

TEST(Spirals, StayInsideTheirConnectedComponent) {
  const TriMesh mesh = tm::two_components();
  const auto neighbours = neighbour_sets(mesh);
  const int n = mesh.num_vertices();
  const Spirals spirals = demea::compute_spirals(mesh, 60);
  expect_valid_spirals(mesh, spirals, 60);
  for (int v = 0; v < n; ++v) {
    const std::vector<int> distance = graph_distances(neighbours, v);
    const int component_size =
        static_cast<int>(std::count_if(distance.begin(), distance.end(), [](int d) { return d >= 0; }));
    for (int s = 0; s < 60; ++s) {
      const int entry = spirals(v, s);
      if (s < component_size) {
        ASSERT_LT(entry, n) << "vertex " << v << " padded before its component was used up";
        EXPECT_GE(distance[entry], 0) << "vertex " << v << " reached the other component";
      } else {
        EXPECT_EQ(entry, n);
      }
    }
  }
}

TEST(Spirals, NonManifoldEdgeFallsBackToIndexOrder) {
  TriMesh mesh;  // three triangles on the edge 0-1
  mesh.V.resize(5, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1;
  mesh.F.resize(3, 3);
  mesh.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const Spirals spirals = demea::compute_spirals(mesh, 6);
  expect_valid_spirals(mesh, spirals, 6);
  EXPECT_EQ(spirals.row(0), (Eigen::RowVectorXi(6) << 0, 1, 2, 3, 4, 5).finished());
  EXPECT_EQ(spirals.row(1), (Eigen::RowVectorXi(6) << 1, 0, 2, 3, 4, 5).finished());
  // Vertex 2 has one fan (0, 1); its 2-ring comes through the index-ordered list of 0.
  EXPECT_EQ(spirals.row(2), (Eigen::RowVectorXi(6) << 2, 0, 1, 3, 4, 5).finished());
}

TEST(Spirals, SeveralFansAtOneVertexFallBackToIndexOrder) {
  TriMesh mesh;  // bow tie: two triangles meeting only at vertex 0
  mesh.V.resize(5, 3);
  mesh.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0;
  mesh.F.resize(2, 3);
  mesh.F << 0, 2, 1, 0, 3, 4;
  const Spirals spirals = demea::compute_spirals(mesh, 5);
  expect_valid_spirals(mesh, spirals, 5);
  EXPECT_EQ(spirals.row(0), (Eigen::RowVectorXi(5) << 0, 1, 2, 3, 4).finished());
  EXPECT_EQ(spirals.row(1), (Eigen::RowVectorXi(5) << 1, 0, 2, 3, 4).finished());
}

TEST(Spirals, InconsistentWindingAndDegenerateFacesNeverFail) {
  TriMesh mesh = tm::grid(3, 3);
  mesh.F.row(4).reverseInPlace();  // one face wound the other way
  mesh.F.conservativeResize(mesh.num_faces() + 1, 3);
  mesh.F.row(mesh.num_faces() - 1) << 5, 5, 15;  // degenerate, the only link between 5 and 15
  const int length = 12;
  expect_valid_spirals(mesh, demea::compute_spirals(mesh, length), length);
}

TEST(Spirals, PaddingUsesTheDummyVertexAfterTheComponent) {
  TriMesh mesh;
  mesh.V.resize(4, 3);  // vertex 3 is in no face
  mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5;
  mesh.F.resize(1, 3);
  mesh.F << 0, 1, 2;
  const Spirals spirals = demea::compute_spirals(mesh, 5);
  EXPECT_EQ(spirals.row(0), (Eigen::RowVectorXi(5) << 0, 1, 2, 4, 4).finished());
  EXPECT_EQ(spirals.row(2), (Eigen::RowVectorXi(5) << 2, 0, 1, 4, 4).finished());
  EXPECT_EQ(spirals.row(3), (Eigen::RowVectorXi(5) << 3, 4, 4, 4, 4).finished());
}

TEST(Spirals, DilationTakesEveryDthEntryOfTheUndilatedSpiral) {
  const TriMesh mesh = tm::lumpy_sphere(2);
  const int length = 9;
  for (const int dilation : {2, 3}) {
    const Spirals dilated = demea::compute_spirals(mesh, length, dilation);
    const Spirals full = demea::compute_spirals(mesh, (length - 1) * dilation + 1);
    for (int v = 0; v < mesh.num_vertices(); ++v)
      for (int s = 0; s < length; ++s) EXPECT_EQ(dilated(v, s), full(v, s * dilation));
  }
}

TEST(Spirals, LongerSpiralsExtendShorterOnes) {
  const TriMesh mesh = tm::body_like(400);
  const Spirals short_spirals = demea::compute_spirals(mesh, 9);
  const Spirals long_spirals = demea::compute_spirals(mesh, 30);
  EXPECT_EQ(short_spirals, long_spirals.leftCols(9));
}

TEST(Spirals, Deterministic) {
  const TriMesh mesh = tm::two_components();
  EXPECT_EQ(demea::compute_spirals(mesh, 15, 2), demea::compute_spirals(mesh, 15, 2));
}

TEST(Spirals, DefaultLengthFollowsTheMeanValence) {
  EXPECT_EQ(demea::default_spiral_length(tm::icosphere(2)), 9);  // mean valence just below 6
  const TriMesh grid = tm::grid(4, 4);
  const auto neighbours = neighbour_sets(grid);
  int valence_sum = 0;
  for (const auto& set : neighbours) valence_sum += static_cast<int>(set.size());
  const int mean_ceil = (valence_sum + grid.num_vertices() - 1) / grid.num_vertices();
  EXPECT_EQ(demea::default_spiral_length(grid), 1 + mean_ceil + 2);
  TriMesh triangle;
  triangle.V.resize(3, 3);
  triangle.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  triangle.F.resize(1, 3);
  triangle.F << 0, 1, 2;
  EXPECT_EQ(demea::default_spiral_length(triangle), 4);  // 1 + 2 + 2 capped at 3 + 1
}

TEST(Spirals, RejectsBadArguments) {
  const TriMesh mesh = tm::grid(2, 2);
  EXPECT_THROW(demea::compute_spirals(mesh, 0), demea::Error);
  EXPECT_THROW(demea::compute_spirals(mesh, 9, 0), demea::Error);
  TriMesh broken = mesh;
  broken.F(0, 1) = 99;
  EXPECT_THROW(demea::compute_spirals(broken, 9), demea::Error);
}

}  // namespace
