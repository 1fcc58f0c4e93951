// The headless renderer: depths against hand-computed values, PNG files, network input, noise,
// random views and whole-dataset rendering (deterministic for a seed).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/render/dataset_images.hpp"
#include "demea/render/raster.hpp"
#include "test_meshes.hpp"

namespace {

using namespace demea;
using namespace demea::render;

// 16 x 16 pixels, f = 100 px, looking along +z from the origin.
Camera identity_camera(int size = 16) {
  Camera camera;
  camera.width = camera.height = size;
  camera.fx = camera.fy = 100;
  camera.cx = camera.cy = 0.5 * size;
  return camera;
}

TriMesh quad(double half, const std::function<double(double)>& z_of_x) {
  TriMesh m;
  m.V.resize(4, 3);
  m.V << -half, -half, z_of_x(-half), half, -half, z_of_x(half), half, half, z_of_x(half), -half, half, z_of_x(-half);
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  return m;
}

// A cube of side 1 centred at `centre`, 12 triangles.
TriMesh cube(const Eigen::Vector3d& centre) {
  TriMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    m.V.row(i) = (centre + Eigen::Vector3d((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5)).transpose();
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("demea_core_render_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(Render, TriangleFacingTheCameraHasItsDistanceAsDepthEverywhere) {
  TriMesh triangle;
  triangle.V.resize(3, 3);
  triangle.V << -10, -10, 2, 10, -10, 2, 0, 10, 2;
  triangle.F.resize(1, 3);
  triangle.F << 0, 1, 2;
  const Raster raster = rasterise(triangle.V, triangle.F, identity_camera());
  int covered = 0;
  for (int i = 0; i < raster.pixels(); ++i) {
    ASSERT_EQ(raster.face[static_cast<size_t>(i)], 0);  // it covers the whole view
    EXPECT_FLOAT_EQ(raster.depth[static_cast<size_t>(i)], 2.0f);
    covered += 1;
  }
  EXPECT_EQ(covered, 256);
}

TEST(Render, TiltedPlaneDepthIsPerspectiveCorrect) {
  // z = 2 + 0.5 x: the ray through column u hits it at z = 2 / (1 - 0.5 (u + 0.5 - cx) / fx).
  const TriMesh plane = quad(1.5, [](double x) { return 2 + 0.5 * x; });
  const Camera camera = identity_camera();
  const Raster raster = rasterise(plane.V, plane.F, camera);
  for (int row = 0; row < 16; ++row)
    for (int column = 0; column < 16; ++column) {
      const double expected = 2 / (1 - 0.5 * (column + 0.5 - camera.cx) / camera.fx);
      ASSERT_NEAR(raster.depth[static_cast<size_t>(row * 16 + column)], expected, 2e-6) << row << "," << column;
    }
}

TEST(Render, CubeOnTheViewAxisShowsItsFrontFaceAtTheKnownDepthAndSize) {
  // From the origin towards (0, 0, 3): the front face at z = 2.5 spans +-0.5 / 2.5 fx pixels around
  // the centre. 64 pixels and 60 degrees: fx = 32 / tan 30 = 55.43, half width 11.09 px, so the pixel
  // centres 21.5 .. 42.5 (22 columns, 22 rows) see it, and nothing else is visible.
  const Camera camera = look_at({0, 0, 0}, {0, 0, 3}, {0, 1, 0}, 64, 60);
  EXPECT_NEAR(camera.fx, 32 / std::tan(M_PI / 6), 1e-9);
  const TriMesh box = cube({0, 0, 3});
  const Raster raster = rasterise(box.V, box.F, camera);
  int covered = 0;
  for (int i = 0; i < raster.pixels(); ++i) {
    if (raster.face[static_cast<size_t>(i)] < 0) continue;
    ++covered;
    EXPECT_NEAR(raster.depth[static_cast<size_t>(i)], 2.5, 1e-6);
    const int column = i % 64, row = i / 64;
    EXPECT_TRUE(column >= 21 && column <= 42 && row >= 21 && row <= 42) << column << "," << row;
  }
  EXPECT_EQ(covered, 22 * 22);
}

TEST(Render, LambertianShadingAndViewCosinesOfAPlaneFacingTheCamera) {
  // The quad's normal is -z (towards the camera) on both sides' renders; the pixel centre
  // (8.5, 8.5) is 0.005 sqrt 2 off the axis, so its view cosine is cos(atan 0.00707) = 0.999975.
  const TriMesh plane = quad(1, [](double) { return 2.0; });
  const Camera camera = identity_camera();
  const Raster raster = rasterise(plane.V, plane.F, camera);
  const auto normals = pixel_normals(raster, plane.V, plane.F, camera);
  const auto cosines = view_cosines(raster, normals, camera);
  const size_t centre = 8 * 16 + 8;
  EXPECT_NEAR(cosines[centre], std::cos(std::atan(0.005 * std::sqrt(2.0))), 1e-6);
  // A light from the camera: albedo 0.8 x 255 = 204; from 60 degrees off: 0.8 (0.15 + 0.85 x 0.5) 255 = 117.3.
  const std::vector<Eigen::Vector3f> grey(4, Eigen::Vector3f::Constant(0.8f));
  EXPECT_EQ(shade_lambertian(raster, plane.F, grey, normals, {0, 0, -1}).rgb[3 * centre], 204);
  EXPECT_EQ(shade_lambertian(raster, plane.F, grey, normals, {std::sin(M_PI / 3), 0, -0.5}).rgb[3 * centre + 2], 117);
  TriMesh far_corner = plane;
  far_corner.V.col(0).array() += 100;  // out of view: background stays black
  EXPECT_EQ(shade_lambertian(rasterise(far_corner.V, far_corner.F, camera), far_corner.F, grey, normals, {0, 0, -1}).rgb[3 * centre], 0);
}

TEST(Render, VertexColoursAreInterpolatedOverTheFace) {
  // The image (fx 100) sees the quad's middle only. Pixel (8.5, 8.5) looks through (0.01, 0.01) on
  // the diagonal from corner 0 (-1, -1, red) to corner 2 (1, 1, blue): weights 0.495 and 0.505. The
  // light comes from the camera, so ambient + (1 - ambient) n.l = 1: red 126.2, blue 128.8.
  const TriMesh plane = quad(1, [](double) { return 2.0; });
  const Camera camera = identity_camera();
  const Raster raster = rasterise(plane.V, plane.F, camera);
  const auto normals = pixel_normals(raster, plane.V, plane.F, camera);
  const std::vector<Eigen::Vector3f> albedo = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 1, 0}};
  const RgbImage image = shade_lambertian(raster, plane.F, albedo, normals, {0, 0, -1});
  const size_t centre = 8 * 16 + 8;
  EXPECT_EQ(image.rgb[3 * centre], 126);
  EXPECT_EQ(image.rgb[3 * centre + 1], 0);
  EXPECT_EQ(image.rgb[3 * centre + 2], 129);
  const size_t towards_corner0 = 1 * 16 + 1;  // (1.5, 1.5) looks through (-0.13, -0.13): red 0.565
  EXPECT_EQ(image.rgb[3 * towards_corner0], 144);
}

TEST(Render, ColourChartSeparatesTheTemplatesCorners) {
  // Low corner: gradient 0.3, checker cell 0 (x 1); high corner: gradient 1, cell 7 + 7 + 7 (x 0.7).
  const TriMesh box = cube({0, 0, 0});
  const auto colours = template_colour_chart(box.V);
  ASSERT_EQ(colours.size(), 8u);
  EXPECT_TRUE(colours[0].isApprox(Eigen::Vector3f(0.3f, 0.3f, 0.3f)));
  EXPECT_TRUE(colours[7].isApprox(Eigen::Vector3f(0.7f, 0.7f, 0.7f)));
  EXPECT_TRUE(colours[1].isApprox(Eigen::Vector3f(0.7f, 0.21f, 0.21f)));  // x high only: cell 7, odd
}

TEST(Render, NearerSurfaceWinsWhicheverIsDrawnFirst) {
  const TriMesh near = quad(5, [](double) { return 2.0; }), far = quad(5, [](double) { return 3.0; });
  for (const auto& meshes : {std::vector<TriMesh>{near, far}, std::vector<TriMesh>{far, near}}) {
    const TriMesh both = demea::testing::concatenate(meshes);
    const Raster raster = rasterise(both.V, both.F, identity_camera());
    for (float z : raster.depth) ASSERT_FLOAT_EQ(z, 2.0f);
  }
}

TEST(Render, DepthPngStoresMillimetresAndReadsBack) {
  const std::string dir = temp_dir("png");
  DepthImage depth{3, 2, {0.0f, 0.3f, 1.2344f, 7.0f, 65.0f, 0.0005f}};
  write_depth_png(dir + "/d.png", depth);
  const DepthImage back = read_depth_png(dir + "/d.png");
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  const std::vector<float> expected = {0.0f, 0.3f, 1.234f, 7.0f, 65.0f, 0.001f};
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_FLOAT_EQ(back.metres[i], expected[i]) << i;

  RgbImage rgb{2, 1, {1, 2, 3, 250, 128, 0}};
  write_rgb_png(dir + "/c.png", rgb);
  EXPECT_EQ(read_rgb_png(dir + "/c.png").rgb, rgb.rgb);
  // An RGB image is not a depth image, and text is not a PNG: both errors name the file.
  try {
    read_depth_png(dir + "/c.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/c.png: a depth image must be a 16-bit greyscale PNG"), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/t.png") << "not a png";
  EXPECT_THROW(read_rgb_png(dir + "/t.png"), Error);
  // A truncated PNG.
  const std::string bytes = slurp(dir + "/d.png");
  std::ofstream(dir + "/cut.png", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    read_depth_png(dir + "/cut.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(dir + "/cut.png: ", 0), 0u) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Render, NetworkDepthInputMapsTheSensorRangeToPlusMinusOne) {
  EXPECT_FLOAT_EQ(normalised_depth(0.3), -1.0f);
  EXPECT_FLOAT_EQ(normalised_depth(7.0), 1.0f);
  EXPECT_NEAR(normalised_depth(3.65), 0.0f, 1e-6);
  DepthImage depth{2, 2, {0.3f, 7.0f, 3.65f, 0.0f}};
  const auto same = network_depth_input(depth, 2, DepthNormalisation::Range);  // same size: no blending
  ASSERT_EQ(same.size(), 4u);
  EXPECT_NEAR(same[0], -1, 1e-6);
  EXPECT_NEAR(same[1], 1, 1e-6);
  EXPECT_NEAR(same[2], 0, 1e-6);
  EXPECT_NEAR(same[3], 1, 1e-6);  // no depth: the far end
  const DepthImage flat{4, 4, std::vector<float>(16, 1.64f)};
  for (float v : network_depth_input(flat, 2, DepthNormalisation::Range)) EXPECT_NEAR(v, normalised_depth(1.64), 1e-6);
}

TEST(Render, BodyCropFillsTheInputWithTheForegroundAndCentresItsDepth) {
  // A 4 x 4 foreground block, left half at 1 m, right half at 2 m, in a 16 x 16 image.
  DepthImage depth{16, 16, std::vector<float>(256, 0.0f)};
  for (int row = 5; row < 9; ++row)
    for (int column = 3; column < 7; ++column) depth.metres[static_cast<size_t>(row * 16 + column)] = column < 5 ? 1.0f : 2.0f;
  const auto input = network_depth_input(depth, 8, DepthNormalisation::BodyCrop);
  const float half_gap = 0.5f * (normalised_depth(2.0) - normalised_depth(1.0));
  for (int row = 0; row < 8; ++row)
    for (int column = 0; column < 8; ++column) {
      const float v = input[static_cast<size_t>(row * 8 + column)];
      if (column == 0) {
        EXPECT_NEAR(v, -half_gap, 1e-5);  // the crop is the block itself
      } else if (column == 7) {
        EXPECT_NEAR(v, half_gap, 1e-5);
      }
      EXPECT_LT(std::abs(v), half_gap + 1e-5);  // no background (2) anywhere
    }
  double mean = 0;
  for (float v : input) mean += v / 64.0;
  EXPECT_NEAR(mean, 0.0, 1e-5);
  // Nothing in view: all background.
  for (float v : network_depth_input(DepthImage{4, 4, std::vector<float>(16, 0.0f)}, 4, DepthNormalisation::BodyCrop))
    EXPECT_EQ(v, 2.0f);
}

TEST(Render, KinectNoiseDropsGrazingPixelsAndHasTheModelsSpread) {
  DepthImage depth{100, 100, std::vector<float>(10000, 1.0f)};
  std::vector<float> cosines(10000, 1.0f);
  for (size_t i = 0; i < 100; ++i) cosines[i] = 0.1f;  // beyond 80 degrees: always dropped
  std::mt19937_64 rng(7), again(7);
  DepthImage noisy = depth, noisy_again = depth;
  add_kinect_noise(noisy, cosines, rng);
  add_kinect_noise(noisy_again, cosines, again);
  EXPECT_EQ(noisy.metres, noisy_again.metres);
  double sum = 0, squares = 0;
  for (size_t i = 0; i < 10000; ++i) {
    if (i < 100) {
      EXPECT_EQ(noisy.metres[i], 0.0f);
      continue;
    }
    ASSERT_GT(noisy.metres[i], 0.9f);
    sum += noisy.metres[i] - 1.0;
    squares += (noisy.metres[i] - 1.0) * (noisy.metres[i] - 1.0);
  }
  const double mean = sum / 9900, spread = std::sqrt(squares / 9900 - mean * mean);
  // sigma(1 m) = 1.884 mm and steps of 2.85 mm: sqrt(1.884^2 + 2.85^2 / 12) = 2.06 mm.
  EXPECT_NEAR(mean, 0.0, 3e-4);
  EXPECT_GT(spread, 1.6e-3);
  EXPECT_LT(spread, 2.6e-3);
}

TEST(Render, RandomViewsSeeTheWholeMeshBeyondTheNearPlaneAndRepeatForASeed) {
  const TriMesh sphere = demea::testing::icosphere(2);
  const Vertices small = sphere.V * 0.08;  // a hand-sized ball: the near plane decides the distance
  ViewSampling sampling;
  sampling.size = 64;
  std::mt19937_64 rng(3), again(3);
  for (int k = 0; k < 20; ++k) {
    const Camera camera = random_view(small, facing_axis(small), long_axis(small), sampling, rng);
    const Camera same = random_view(small, facing_axis(small), long_axis(small), sampling, again);
    EXPECT_EQ(camera.rotation, same.rotation);
    EXPECT_EQ(camera.translation, same.translation);
    for (Eigen::Index i = 0; i < small.rows(); ++i) {
      const Eigen::Vector3d p = camera.to_camera(small.row(i).transpose());
      ASSERT_GE(p.z(), sampling.near_m - 1e-9);
      const Eigen::Vector2d s = camera.project(p);
      ASSERT_TRUE(s.x() > 0 && s.x() < 64 && s.y() > 0 && s.y() < 64);
    }
  }
}

// Writes an icosphere dataset (units m) of 3 train and 2 test samples.
std::string write_sphere_dataset(const std::string& dir) {
  const TriMesh sphere = demea::testing::icosphere(2);
  DatasetMeta meta;
  NpyWriter train(dir + "/train.npy", sphere.num_vertices()), test(dir + "/test.npy", sphere.num_vertices());
  for (int k = 0; k < 5; ++k) {
    Vertices V = sphere.V;
    V.col(0) *= 1.0 + 0.2 * k;
    (k < 3 ? train : test).append(V);
    (k < 3 ? meta.train_labels : meta.test_labels).push_back({"a", "s", k});
  }
  train.close();
  test.close();
  write_dataset_files(dir, sphere, meta);
  return dir;
}

TEST(Render, DatasetRenderingIsDeterministicForASeedAndReadsBackAsAnImageSet) {
  const std::string root = temp_dir("dataset");
  const std::string data = write_sphere_dataset(root);
  RenderOptions options;
  options.views = 2;
  options.sampling.size = 32;
  options.noise = SensorNoise::Kinect;
  options.seed = 5;
  const RenderReport report = render_dataset(data, root + "/a", options);
  EXPECT_EQ(report.images, 10);
  EXPECT_EQ(report.rendered, 10);
  render_dataset(data, root + "/b", options);
  options.seed = 6;
  render_dataset(data, root + "/c", options);
  EXPECT_EQ(slurp(root + "/a/train/000002_01.png"), slurp(root + "/b/train/000002_01.png"));
  EXPECT_EQ(slurp(root + "/a/train/cameras.json"), slurp(root + "/b/train/cameras.json"));
  EXPECT_NE(slurp(root + "/a/train/000002_01.png"), slurp(root + "/c/train/000002_01.png"));

  const ImageSet set = ImageSet::open(root + "/a");
  EXPECT_EQ(set.modality, Modality::Depth);
  EXPECT_EQ(set.size, 32);
  ASSERT_EQ(set.train.size(), 6u);
  ASSERT_EQ(set.test.size(), 4u);
  EXPECT_EQ(set.test[3].sample, 1);
  EXPECT_EQ(set.test[3].view, 1);
  // The sphere fills the middle of the view at a depth between the near plane and a few metres.
  const DepthImage depth = read_depth_png(set.test[3].path);
  const float centre = depth.metres[16 * 32 + 16];
  EXPECT_GT(centre, 0.3f);
  EXPECT_LT(centre, 7.0f);
  EXPECT_EQ(depth.metres[0], 0.0f);

  // Continuing the same set renders nothing new; other options in the same folder are refused.
  options.seed = 5;
  std::filesystem::remove(root + "/a/test/000000_00.png");
  EXPECT_EQ(render_dataset(data, root + "/a", options).rendered, 1);
  EXPECT_EQ(slurp(root + "/a/test/000000_00.png"), slurp(root + "/b/test/000000_00.png"));
  options.views = 1;
  EXPECT_THROW(render_dataset(data, root + "/a", options), Error);
  EXPECT_THROW(ImageSet::open(root), Error);  // no images.json
  std::filesystem::remove_all(root);
}

}  // namespace
