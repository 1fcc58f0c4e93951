// demea data render, train-image, reconstruct and track through the real binary on a tiny dataset
// (162-vertex stretched spheres, a DEMEA autoencoder trained for one epoch), and bad input refused
// with a message naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "point_cache.hpp"
#include "demea/data/dataset.hpp"
#include "demea/io/mesh_io.hpp"
#include "demea/render/image.hpp"
#include "tiny_trained_bundle.hpp"

namespace {

using namespace demea;
namespace fs = std::filesystem;
using demea::testing::run_cli;

const std::string kHandBundle = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-8.demea";
const std::string kDemoDepthBundle = std::string(DEMEA_RESOURCE_DIR) + "/models/hand-demea-32-d2m.demea";

struct Folder {
  std::string path = demea::testing::temp_path("image_cli");
  Folder() { fs::create_directories(path); }
  ~Folder() { fs::remove_all(path); }
  std::string operator/(const std::string& name) const { return path + "/" + name; }
};

TEST(CliImage, RenderTrainInspectReconstructAndTrackATinyDepthModel) {
  Folder dir;
  demea::testing::train_tiny_bundle(dir / "data", dir / "ae.demea");
  auto run = run_cli("data render " + dir / "data" + " --modality depth --size 32 --views 2 --noise kinect --seed 3 --out " +
                     dir / "images");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("32 images"), std::string::npos) << run.out;  // (12 + 4) x 2
  EXPECT_EQ(render::read_depth_png(dir / "images/train/000011_01.png").width, 32);

  run = run_cli("train-image --bundle " + dir / "ae.demea" + " --images " + dir / "images" +
                " --modality depth --backbone resnet18 --size 32 --epochs 1 --threads 1 --out " + dir / "d2m.demea");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("test error mean"), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(dir / "d2m.demea.ckpt"));
  EXPECT_TRUE(fs::exists(dir / "d2m.loss.csv"));

  run = run_cli("bundle inspect " + dir / "d2m.demea" + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto info = nlohmann::json::parse(run.out);
  EXPECT_EQ(info["image_encoder"]["backbone"], "resnet18");
  EXPECT_EQ(info["image_encoder"]["modality"], "depth");
  EXPECT_EQ(info["image_encoder"]["training_curve"].size(), 1u);  // resuming: engine_nn_image_test
  EXPECT_EQ(info["image_encoder"]["test_errors"]["images"], 8);

  run = run_cli("reconstruct " + dir / "d2m.demea" + " " + dir / "images/test/000001_00.png --out " + dir / "one.obj");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(load_mesh(dir / "one.obj", template_vertex_order()).num_vertices(), 162);

  const std::string frames = dir / "images/test/000000_00.png " + dir / "images/test/000001_00.png " +
                             dir / "images/test/000002_00.png";
  run = run_cli("track " + dir / "d2m.demea" + " " + frames + " --alpha 0.5 --out " + dir / "track");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(fs::exists(dir / "track/track_0002.obj"));
  // A tracked sequence is an export source like any other: point caches and animated glTF.
  for (const char* target : {"track.pc2", "track.mdd", "track.glb"}) {
    run = run_cli("track " + dir / "d2m.demea" + " " + frames + " --alpha 0.5 --out " + dir / target);
    ASSERT_EQ(run.exit_code, 0) << target << ": " << run.err;
    EXPECT_TRUE(fs::exists(dir / target)) << target;
  }
  const PointCache cache = read_pc2(dir / "track.pc2");
  ASSERT_EQ(cache.frames.size(), 3u);
  EXPECT_EQ(cache.frames[0].rows(), 162);
  EXPECT_EQ(read_mdd(dir / "track.mdd").frames.size(), 3u);
  EXPECT_TRUE(fs::exists(dir / "track.obj"));  // the caches' base mesh
  // alpha 1 decodes each frame on its own: its first and last frames equal reconstruct's.
  run = run_cli("track " + dir / "d2m.demea" + " " + frames + " --alpha 1 --out " + dir / "raw");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const TriMesh raw = load_mesh(dir / "raw/track_0001.obj", template_vertex_order());
  const TriMesh single = load_mesh(dir / "one.obj", template_vertex_order());
  EXPECT_LT((raw.V - single.V).cwiseAbs().maxCoeff(), 1e-5);
  const TriMesh smoothed = load_mesh(dir / "track/track_0001.obj", template_vertex_order());
  EXPECT_GT((smoothed.V - single.V).cwiseAbs().maxCoeff(), 0.0);

  // eval-track: the 4 test samples are one sequence (labels a/s/12..15), seen in view 0 and 1; only
  // view 0 counts. alpha 0 holds the first frame's code: no predicted motion at all.
  run = run_cli("eval-track " + dir / "d2m.demea" + " " + dir / "images" + " --alphas 1,0 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto tracking = nlohmann::json::parse(run.out.substr(run.out.find('{')));
  EXPECT_EQ(tracking["sequences"], 1);
  EXPECT_EQ(tracking["frames"], 4);
  ASSERT_EQ(tracking["alphas"].size(), 2u);
  const auto& unsmoothed = tracking["alphas"][0];
  const auto& frozen = tracking["alphas"][1];
  EXPECT_GT(unsmoothed["error"].get<double>(), 0.0);
  EXPECT_EQ(frozen["predicted_motion"].get<double>(), 0.0);
  const Dataset data = Dataset::open(dir / "data");
  double truth = 0;
  for (int t = 1; t < 4; ++t)
    truth += (data.test().sample_vertices(t) - data.test().sample_vertices(t - 1)).rowwise().norm().mean() / 3;
  EXPECT_NEAR(frozen["true_motion"].get<double>(), truth, 1e-6);
  EXPECT_NEAR(unsmoothed["jitter"].get<double>(),
              unsmoothed["predicted_motion"].get<double>() - unsmoothed["true_motion"].get<double>(), 1e-12);
  run = run_cli("eval-track " + dir / "d2m.demea" + " " + dir / "images" + " --alphas 1,1.5");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--alphas"), std::string::npos) << run.err;

  // Bad input: an RGB image for a depth model, an alpha outside [0, 1], an autoencoder bundle.
  render::write_rgb_png(dir / "colour.png", render::RgbImage{4, 4, std::vector<uint8_t>(48, 9)});
  run = run_cli("reconstruct " + dir / "d2m.demea" + " " + dir / "colour.png --out " + dir / "x.obj");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(dir / "colour.png: a depth image must be a 16-bit greyscale PNG"), std::string::npos) << run.err;
  run = run_cli("track " + dir / "d2m.demea" + " " + frames + " --alpha 2 --out " + dir / "t2");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("--alpha"), std::string::npos) << run.err;
  run = run_cli("reconstruct " + dir / "ae.demea" + " " + dir / "images/test/000001_00.png --out " + dir / "x.obj");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(dir / "ae.demea: an autoencoder bundle without image encoder"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "x.obj"));
}

TEST(CliImage, ShippedHandDepthModelReconstructsHandsItNeverSaw) {
  // Hands of another generator seed than the demo's training set, rendered as the demo's images
  // were (128 x 128 depth). The model's error on its own test set is 5.8 mm, on these three 7.1 mm.
  Folder dir;
  auto run = run_cli("data hand --count 30 --seed 7 --out " + dir / "hands");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  run = run_cli("data render " + dir / "hands" + " --modality depth --size 128 --seed 1 --out " + dir / "images");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Dataset data = Dataset::open(dir / "hands");
  ASSERT_EQ(data.test().samples(), 3);
  double error = 0;
  for (int sample = 0; sample < 3; ++sample) {
    const std::string png = dir / ("images/test/00000" + std::to_string(sample) + "_00.png");
    run = run_cli("reconstruct " + kDemoDepthBundle + " " + png + " --out " + dir / "hand.obj");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Vertices millimetres = load_mesh(dir / "hand.obj", template_vertex_order()).V;  // the bundle's units
    error += (millimetres - data.test().sample_vertices(sample)).rowwise().norm().mean() / 3;
  }
  std::cout << "shipped hand depth model, 3 unseen hands: " << error << " mm\n";
  EXPECT_LT(error, 15.0);
}

TEST(CliImage, MissingOrMismatchedInputsAreRefusedNamingTheFile) {
  Folder dir;
  auto run = run_cli("data render " + dir / "nothing" + " --modality depth --out " + dir / "images");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(dir / "nothing"), std::string::npos) << run.err;
  run = run_cli("data render " + dir / "nothing" + " --modality infrared --out " + dir / "images");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("unknown modality 'infrared'"), std::string::npos) << run.err;
  run = run_cli("train-image --bundle " + kHandBundle + " --images " + dir / "none" + " --modality depth --out " + dir / "d.demea");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(dir / "none: not an image set"), std::string::npos) << run.err;
  run = run_cli("train-image --bundle " + kHandBundle + " --images " + dir / "none" + " --backbone vgg --out " + dir / "d.demea");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("unknown backbone 'vgg'"), std::string::npos) << run.err;
  std::ofstream(dir / "frame.png") << "not a png";
  run = run_cli("reconstruct " + kHandBundle + " " + dir / "frame.png --out " + dir / "x.obj");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("hand-demea-8.demea: an autoencoder bundle without image encoder"), std::string::npos) << run.err;
}

}  // namespace
