// `demea export` and the sequence commands' export options, through the real binary on the demo
// hand: axis and scale applied to the decoder's output, point caches with their base mesh, and bad
// options or formats refused with a message naming them.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_run.hpp"
#include "demea/io/export_options.hpp"
#include "point_cache.hpp"
#include "demea/io/mesh_io.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;

const std::string kBundle = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea";
const std::string kLatent = "1,-1,0.5,0,0,2,0,-1";

TEST(CliExport, AxisAndScaleApplyToTheDecodedMeshInItsOrder) {
  const std::string plain = demea::testing::temp_path("plain.obj"), turned = demea::testing::temp_path("turned.obj");
  ASSERT_EQ(demea::testing::run_cli("decode " + kBundle + " --latent " + kLatent + " --out " + plain).exit_code, 0);
  const auto run = demea::testing::run_cli("export " + kBundle + " --latent " + kLatent + " --up z --scale 2 --out " + turned);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("1159 vertices"), std::string::npos) << run.out;
  const TriMesh a = load_mesh(plain, template_vertex_order()), b = load_mesh(turned, template_vertex_order());
  ASSERT_EQ(a.num_vertices(), b.num_vertices());
  EXPECT_EQ(a.F, b.F);
  EXPECT_LT((to_file_frame(a.V, UpDirection{}, UpAxis::Z, 2) - b.V).cwiseAbs().maxCoeff(), 1e-9);
  fs::remove(plain);
  fs::remove(turned);
}

TEST(CliExport, BadAxisScaleAndFormatAreNamed) {
  const std::string out = demea::testing::temp_path("x.obj");
  auto run = demea::testing::run_cli("export " + kBundle + " --latent " + kLatent + " --up x --out " + out);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--up"), std::string::npos) << run.err;
  run = demea::testing::run_cli("export " + kBundle + " --latent " + kLatent + " --scale -3 --out " + out);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--scale"), std::string::npos) << run.err;
  const std::string odd = demea::testing::temp_path("x.unknownformat");
  run = demea::testing::run_cli("export " + kBundle + " --latent " + kLatent + " --out " + odd);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(odd), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(odd));
}

TEST(CliExport, InterpolateWritesAnMddWithItsBaseMesh) {
  const std::string a = demea::testing::temp_path("a.obj"), b = demea::testing::temp_path("b.obj");
  ASSERT_EQ(demea::testing::run_cli("decode " + kBundle + " --latent 0,0,0,0,0,0,0,0 --out " + a).exit_code, 0);
  ASSERT_EQ(demea::testing::run_cli("decode " + kBundle + " --latent " + kLatent + " --out " + b).exit_code, 0);
  const std::string mdd = demea::testing::temp_path("clip.mdd");
  const auto run = demea::testing::run_cli("interpolate " + kBundle + " --from " + a + " --to " + b +
                                           " --frames 5 --fps 24 --up y --out " + mdd);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string base = demea::testing::temp_path("clip.obj");
  EXPECT_NE(run.out.find(base), std::string::npos) << run.out;
  const PointCache cache = read_mdd(mdd);
  ASSERT_EQ(cache.frames.size(), 5u);
  EXPECT_FLOAT_EQ(static_cast<float>(cache.times[1]), 1.f / 24.f);
  // The same interpolation as OBJ frames (the decoder's doubles) agrees with the cache's float32.
  const std::string folder = demea::testing::temp_path("frames");
  ASSERT_EQ(demea::testing::run_cli("interpolate " + kBundle + " --from " + a + " --to " + b + " --frames 5 --out " + folder)
                .exit_code, 0);
  const TriMesh last = load_mesh(folder + "/interpolation_0004.obj", template_vertex_order());
  const double diagonal = (last.V.colwise().maxCoeff() - last.V.colwise().minCoeff()).norm();
  EXPECT_LT((cache.frames.back() - last.V).rowwise().norm().maxCoeff(), 1e-6 * diagonal);
  EXPECT_EQ(load_mesh(base, template_vertex_order()).V, load_mesh(folder + "/interpolation_0000.obj", template_vertex_order()).V);
  for (const auto& p : {a, b, mdd, base}) fs::remove(p);
  fs::remove_all(folder);
}

}  // namespace
