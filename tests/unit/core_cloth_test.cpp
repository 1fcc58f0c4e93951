// Cloth generator: template layout, Bullet simulation invariants, stretch filter, sequence split,
// determinism.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"

using namespace demea;

namespace {

// Short sequences so the suite stays fast; the physics is the same as the CLI's.
ClothOptions quick_options() {
  ClothOptions o;
  o.seconds = 1.0;
  o.steps_per_second = 120;
  o.substeps = 1;
  o.frames_per_sequence = 4;
  return o;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

double stretch(const TriMesh& flat, const Vertices& V) {
  double worst = 0;
  const auto edges = unique_edges(flat.F);
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const double l0 = (flat.V.row(edges(e, 0)) - flat.V.row(edges(e, 1))).norm();
    const double l = (V.row(edges(e, 0)) - V.row(edges(e, 1))).norm();
    worst = std::max(worst, std::abs(l - l0) / l0);
  }
  return worst;
}

// The rotation that best maps the centred flat template onto a centred frame (Kabsch).
Eigen::Matrix3d best_rotation(const Vertices& flat, const Vertices& frame) {
  const Vertices a = flat.rowwise() - flat.colwise().mean(), b = frame.rowwise() - frame.colwise().mean();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(a.transpose() * b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixV() * d * svd.matrixU().transpose();
}

double angle_degrees(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / M_PI;
}

}  // namespace

TEST(ClothTemplate, GridOrderAndSize) {
  const TriMesh t = cloth_template(31, 500.0);
  ASSERT_EQ(t.num_vertices(), 961);
  ASSERT_EQ(t.num_faces(), 1800);
  EXPECT_NEAR(t.V(0, 0), -250.0, 1e-12);
  EXPECT_NEAR(t.V(30, 0), 250.0, 1e-12);   // ix runs first
  EXPECT_NEAR(t.V(31, 1), -250.0 + 500.0 / 30, 1e-12);
  EXPECT_DOUBLE_EQ(t.V.col(2).cwiseAbs().maxCoeff(), 0.0);
  // 30*31 horizontal + 30*31 vertical + 900 diagonals.
  EXPECT_EQ(unique_edges(t.F).rows(), 2 * 30 * 31 + 900);
  // CCW seen from +z: every face normal points up.
  for (int f = 0; f < t.num_faces(); ++f) {
    const Eigen::Vector3d a = t.V.row(t.F(f, 0)), b = t.V.row(t.F(f, 1)), c = t.V.row(t.F(f, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0.0);
  }
}

TEST(ClothSimulation, FramesAreTemplateOrderedFoldedAndDeterministic) {
  const ClothOptions o = quick_options();
  const TriMesh flat = cloth_template(o.resolution, o.side_m * 1000);
  const ClothSequence a = simulate_cloth_sequence(o, 3);
  const ClothSequence again = simulate_cloth_sequence(o, 3);
  ASSERT_EQ(a.frames.size(), 4u);
  ASSERT_EQ(a.max_edge_stretch.size(), 4u);
  for (size_t f = 0; f < a.frames.size(); ++f) {
    ASSERT_EQ(a.frames[f].rows(), 961);
    EXPECT_TRUE(a.frames[f].allFinite());
    // The reported stretch is the stretch of the frame in template order: a wrong node order
    // would give stretches of several hundred percent.
    EXPECT_NEAR(a.max_edge_stretch[f], stretch(flat, a.frames[f]), 1e-9);
    EXPECT_LT(a.max_edge_stretch[f], 0.5);
    EXPECT_NEAR(a.frames[f].colwise().mean().norm(), 0.0, 1e-6);  // centred
    EXPECT_EQ(a.frames[f], again.frames[f]);                       // bitwise identical
  }
  // The sheet is no longer flat: its smallest principal extent is far above zero.
  const Vertices& last = a.frames.back();
  Eigen::Matrix3d cov = last.transpose() * last;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  EXPECT_GT(std::sqrt(eig.eigenvalues()[0] / 961), 5.0);  // mm
  const ClothSequence other = simulate_cloth_sequence(o, 4);
  EXPECT_NE(other.frames.back(), a.frames.back());
}

TEST(ClothSimulation, PinnedNodesKeepTheirDistances) {
  const ClothOptions o = quick_options();
  const TriMesh flat = cloth_template(o.resolution, o.side_m * 1000);
  int checked = 0;
  for (int k = 0; k < 12 && checked == 0; ++k) {
    const ClothSequence s = simulate_cloth_sequence(o, k);
    if (s.pinned.size() < 2) continue;
    const int p = s.pinned.front(), q = s.pinned.back();
    const double rest = (flat.V.row(p) - flat.V.row(q)).norm();
    for (const Vertices& V : s.frames) EXPECT_NEAR((V.row(p) - V.row(q)).norm(), rest, 1e-2);
    ++checked;
  }
  EXPECT_EQ(checked, 1) << "no sequence among the first 12 pinned two nodes";
}

TEST(ClothSimulation, HeldSheetsFollowTwoGripsAndTurnFarLessThanTumblingOnes) {
  ClothOptions o = quick_options();
  o.seconds = 1.5;
  o.frames_per_sequence = 6;
  const TriMesh flat = cloth_template(o.resolution, o.side_m * 1000);
  // The mean angle of every frame's orientation from the first frame of the first sequence.
  const auto mean_turn = [&](ClothMode mode) -> double {
    o.mode = mode;
    Eigen::Matrix3d reference;
    double sum = 0;
    int frames = 0;
    for (int k = 0; k < 4; ++k) {
      const ClothSequence s = simulate_cloth_sequence(o, k);
      if (k == 0) reference = best_rotation(flat.V, s.frames.front());
      for (const Vertices& V : s.frames) sum += angle_degrees(reference, best_rotation(flat.V, V)), ++frames;
      if (mode != ClothMode::held) continue;
      EXPECT_EQ(s.setup.rfind("grips=", 0), 0u) << s.setup;
      EXPECT_GE(s.pinned.size(), 4u) << "two grips of at least two nodes each";
      if (s.pinned.size() < 4) continue;
      // The first and the last gripped node belong to different grips, which push the sheet
      // together (spread down to 0.45 of the rest distance) and never pull it beyond its rest size.
      const int p = s.pinned.front(), q = s.pinned.back();
      const double rest = (flat.V.row(p) - flat.V.row(q)).norm();
      double smallest = 1e9;
      for (const Vertices& V : s.frames) {
        smallest = std::min(smallest, (V.row(p) - V.row(q)).norm() / rest);
        EXPECT_LT((V.row(p) - V.row(q)).norm() / rest, 1.05);
      }
      EXPECT_LT(smallest, 0.97) << "sequence " << k << " never moved its grips together";
    }
    return sum / frames;
  };
  const double tumbling = mean_turn(ClothMode::tumbling), held = mean_turn(ClothMode::held);
  EXPECT_LT(held, 0.5 * tumbling) << "held " << held << " deg, tumbling " << tumbling << " deg";
  o.mode = ClothMode::held;
  EXPECT_EQ(simulate_cloth_sequence(o, 1).frames, simulate_cloth_sequence(o, 1).frames);  // deterministic
  EXPECT_THROW(cloth_mode_from_string("folded"), Error);
  EXPECT_EQ(cloth_mode_from_string(to_string(ClothMode::held)), ClothMode::held);
}

TEST(ClothDataset, SplitsWholeSequencesFiltersStretchAndIsDeterministicForAnyThreadCount) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("demea_cloth_test_" + std::to_string(::getpid()));
  ClothOptions o = quick_options();
  o.count = 16;
  o.seed = 7;
  o.test_fraction = 0.3;
  o.max_edge_stretch = 0.10;
  long long updates = 0;
  Progress progress;
  progress.report = [&](long long done, long long total, const std::string&) {
    EXPECT_LE(done, total);
    ++updates;
    return true;
  };
  o.threads = 1;
  const ClothReport r = generate_cloth_dataset((root / "a").string(), o, progress);
  o.threads = 3;  // parallel batches of sequences must give the same files
  generate_cloth_dataset((root / "b").string(), o);
  EXPECT_EQ(r.train + r.test, 16);
  EXPECT_GT(r.test, 0);
  EXPECT_GT(r.train, 0);
  EXPECT_EQ(updates, r.sequences);
  EXPECT_EQ(read_bytes((root / "a/train.npy").string()), read_bytes((root / "b/train.npy").string()));
  EXPECT_EQ(read_bytes((root / "a/test.npy").string()), read_bytes((root / "b/test.npy").string()));

  const Dataset d = Dataset::open((root / "a").string());
  EXPECT_EQ(d.meta().units, "mm");
  ASSERT_EQ(d.train().samples(), r.train);
  ASSERT_EQ(d.test().samples(), r.test);
  std::set<std::string> train_sequences, test_sequences;
  for (const auto& l : d.meta().train_labels) train_sequences.insert(l.sequence);
  for (const auto& l : d.meta().test_labels) test_sequences.insert(l.sequence);
  for (const auto& s : test_sequences) EXPECT_EQ(train_sequences.count(s), 0u) << s;
  for (int64_t i = 0; i < d.train().samples(); ++i)
    EXPECT_LT(stretch(d.template_mesh(), d.train().sample_vertices(i)), 0.10 + 1e-5);

  std::atomic<bool> cancel{true};
  Progress cancelled;
  cancelled.cancel = &cancel;
  EXPECT_THROW(generate_cloth_dataset((root / "c").string(), o, cancelled), Cancelled);
  EXPECT_FALSE(fs::exists(root / "c/train.npy"));
  fs::remove_all(root);
}

TEST(ClothDataset, RejectsBadOptions) {
  ClothOptions o = quick_options();
  o.count = 0;
  EXPECT_THROW(generate_cloth_dataset("/tmp/unused", o), Error);
  o.count = 5;
  o.test_fraction = 1.0;
  EXPECT_THROW(generate_cloth_dataset("/tmp/unused", o), Error);
}
