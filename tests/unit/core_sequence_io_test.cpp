// Mesh sequence export and the side-by-side strip layout.
#include <gtest/gtest.h>

#include <filesystem>

#include "demea/core/error.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/io/sequence_io.hpp"
#include "test_meshes.hpp"

namespace {

TEST(SequenceIo, FramePathsAreNumberedWithFourDigits) {
  EXPECT_EQ(demea::sequence_frame_path("/out", "interp", 7), "/out/interp_0007.obj");
  EXPECT_EQ(demea::sequence_frame_path("/out", "t", 12345, "ply"), "/out/t_12345.ply");
}

TEST(SequenceIo, SavedFramesReadBackExactlyInOrder) {
  const auto dir = std::filesystem::temp_directory_path() / "demea_core_sequence_io_test" / "frames";
  std::filesystem::remove_all(dir.parent_path());
  const demea::TriMesh sphere = demea::testing::icosphere(1);
  std::vector<demea::Vertices> frames;
  for (int i = 0; i < 3; ++i) frames.push_back(sphere.V * (1.0 + 0.1 * i));
  const auto paths = demea::save_mesh_sequence(dir.string(), "frame", frames, sphere.F);
  ASSERT_EQ(paths.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(paths[i], demea::sequence_frame_path(dir.string(), "frame", static_cast<int>(i)));
    const demea::TriMesh back = demea::load_mesh(paths[i]);
    ASSERT_EQ(back.num_vertices(), sphere.num_vertices());
    EXPECT_LT((back.V - frames[i]).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_EQ(back.F, sphere.F);
  }
  EXPECT_THROW(demea::save_mesh_sequence(dir.string(), "empty", {}, sphere.F), demea::Error);
  frames.push_back(sphere.V.topRows(3));
  EXPECT_THROW(demea::save_mesh_sequence(dir.string(), "mixed", frames, sphere.F), demea::Error);
  std::filesystem::remove_all(dir.parent_path());
}

TEST(SequenceIo, RowLayoutKeepsShapesSeparatesBoxesAndAlignsCentres) {
  const demea::TriMesh sphere = demea::testing::lumpy_sphere(2);
  demea::Vertices moved = sphere.V * 2.0;
  moved.col(1).array() += 5.0;
  const demea::TriMesh row = demea::lay_out_in_row({sphere.V, moved}, sphere.F, 0.5);
  const Eigen::Index n = sphere.V.rows();
  ASSERT_EQ(row.V.rows(), 2 * n);
  ASSERT_EQ(row.F.rows(), 2 * sphere.F.rows());
  EXPECT_EQ(row.F.bottomRows(sphere.F.rows()), (sphere.F.array() + static_cast<int>(n)).matrix());
  EXPECT_LT((row.V.topRows(n) - sphere.V).cwiseAbs().maxCoeff(), 1e-12);  // first mesh stays
  const demea::Vertices second = row.V.bottomRows(n);
  // Only a translation: edge vectors are unchanged.
  EXPECT_LT(((second.row(1) - second.row(0)) - (moved.row(1) - moved.row(0))).norm(), 1e-12);
  const double widest = moved.col(0).maxCoeff() - moved.col(0).minCoeff();
  EXPECT_NEAR(second.col(0).minCoeff() - sphere.V.col(0).maxCoeff(), 0.5 * widest, 1e-9);
  auto centre = [](const demea::Vertices& V) { return 0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff()); };
  EXPECT_NEAR(centre(second).y(), centre(sphere.V).y(), 1e-9);
  EXPECT_NEAR(centre(second).z(), centre(sphere.V).z(), 1e-9);
  EXPECT_THROW(demea::lay_out_in_row({}, sphere.F), demea::Error);
  EXPECT_THROW(demea::lay_out_in_row({sphere.V, sphere.V.topRows(4)}, sphere.F), demea::Error);
}

TEST(SequenceIo, ClipsComeFromLabelsOrderedByFrame) {
  const std::vector<demea::SampleLabel> labels = {
      {"A", "walk", 2}, {"B", "walk", 0}, {"A", "run", 0}, {"A", "walk", 0}, {"A", "walk", 1}, {"B", "jump", 5}};
  EXPECT_EQ(demea::label_identities(labels), (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(demea::label_sequences(labels, "A"), (std::vector<std::string>{"walk", "run"}));
  EXPECT_EQ(demea::label_sequences(labels, "B"), (std::vector<std::string>{"walk", "jump"}));
  EXPECT_EQ(demea::clip_indices(labels, "A", "walk"), (std::vector<int64_t>{3, 4, 0}));
  EXPECT_TRUE(demea::clip_indices(labels, "C", "walk").empty());
}

}  // namespace
