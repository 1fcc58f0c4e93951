#include "demea/render/dataset_images.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "demea/io/atomic_file.hpp"
#include "demea/data/dataset.hpp"
#include "demea/core/error.hpp"
#include "demea/io/gltf.hpp"
#include "demea/render/raster.hpp"

namespace demea::render {

namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "demea-images";
constexpr int kVersion = 1;

// splitmix64: decorrelates the seeds of neighbouring images.
uint64_t mix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

uint64_t image_seed(uint64_t seed, int split, int64_t sample, int view) {
  return mix(mix(mix(seed) ^ static_cast<uint64_t>(split)) ^ static_cast<uint64_t>(sample)) ^ static_cast<uint64_t>(view);
}

std::string image_name(int64_t sample, int view) {
  char name[40];
  std::snprintf(name, sizeof(name), "%06lld_%02d.png", static_cast<long long>(sample), view);
  return name;
}

nlohmann::json vector_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json camera_json(const Camera& camera) {
  nlohmann::json rotation = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation.push_back(camera.rotation(r, c));
  return {{"fx", camera.fx}, {"fy", camera.fy}, {"cx", camera.cx}, {"cy", camera.cy},
          {"rotation", rotation}, {"translation", vector_json(camera.translation)}};
}

// Everything that decides the images' content; a set is continued only when this matches.
nlohmann::json options_json(const RenderOptions& options, const Dataset& data, const Eigen::Vector3d& facing,
                            const Eigen::Vector3d& up) {
  nlohmann::json j = {{"format", kFormat},
          {"version", kVersion},
          {"modality", modality_name(options.modality)},
          {"size", options.sampling.size},
          {"views", options.views},
          {"noise", sensor_noise_name(options.noise)},
          {"seed", options.seed},
          {"max_samples", options.max_samples},
          {"depth_png", "16-bit greyscale, millimetres, 0 = no depth"},
          {"depth_range_m", {kNearDepthMetres, kFarDepthMetres}},
          {"camera", {{"model", "pinhole, OpenCV axes (x right, y down, z forward)"},
                      {"fov_degrees", options.sampling.fov_degrees},
                      {"spread_degrees", options.sampling.spread_degrees},
                      {"margin", options.sampling.margin},
                      {"facing", vector_json(facing)},
                      {"up", vector_json(up)}}},
          {"dataset", {{"dir", fs::absolute(data.dir()).string()},
                       {"units", data.meta().units},
                       {"train_samples", data.train().samples()},
                       {"test_samples", data.test().samples()}}}};
  if (options.modality == Modality::Rgb) j["surface"] = "template colour chart (gradient and checker, docs/reconstruction.md)";
  return j;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  write_file_atomically(path, [&](std::ostream& out) { out << j.dump(1) << "\n"; });
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path, "cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
}

struct Scene {
  Vertices metres;
  const Faces* faces;
  const std::vector<Eigen::Vector3f>* albedo;  // per vertex, for RGB
};

// Renders one image (or only draws its camera when the file exists) and returns its record.
nlohmann::json render_one(const Scene& scene, const RenderOptions& options, const Eigen::Vector3d& facing,
                          const Eigen::Vector3d& up, uint64_t seed, const std::string& path, bool& rendered) {
  std::mt19937_64 rng(seed);
  const Camera camera = random_view(scene.metres, facing, up, options.sampling, rng);
  const Eigen::Vector3d light = random_light(rng);
  nlohmann::json record = camera_json(camera);
  if (options.modality == Modality::Rgb) record["light"] = vector_json(light);
  rendered = !fs::exists(path);
  if (!rendered) return record;
  const Raster raster = rasterise(scene.metres, *scene.faces, camera);
  const auto normals = pixel_normals(raster, scene.metres, *scene.faces, camera);
  if (options.modality == Modality::Rgb) {
    write_rgb_png(path, shade_lambertian(raster, *scene.faces, *scene.albedo, normals, light));
    return record;
  }
  DepthImage depth = depth_image(raster);
  if (options.noise == SensorNoise::Kinect) add_kinect_noise(depth, view_cosines(raster, normals, camera), rng);
  write_depth_png(path, depth);
  return record;
}

void check_options(const RenderOptions& options) {
  if (options.views < 1 || options.views > 99) throw Error("--views must be between 1 and 99");
  if (options.sampling.size < 8 || options.sampling.size > 4096) throw Error("--size must be between 8 and 4096 pixels");
  if (!(options.sampling.spread_degrees >= 0 && options.sampling.spread_degrees <= 180))
    throw Error("--spread must be between 0 and 180 degrees");
  if (options.modality == Modality::Rgb && options.noise != SensorNoise::None)
    throw Error("--noise applies to depth images only");
}

}  // namespace

const char* modality_name(Modality modality) { return modality == Modality::Depth ? "depth" : "rgb"; }

Modality parse_modality(const std::string& name) {
  for (auto m : {Modality::Depth, Modality::Rgb})
    if (name == modality_name(m)) return m;
  throw Error("unknown modality '" + name + "' (expected depth or rgb)");
}

int modality_channels(Modality modality) { return modality == Modality::Depth ? 1 : 3; }

RenderReport render_dataset(const std::string& data_dir, const std::string& out_dir, const RenderOptions& options,
                            const Progress& progress) {
  check_options(options);
  const auto start = std::chrono::steady_clock::now();
  const Dataset data = Dataset::open(data_dir);
  const double to_metres = units_to_metres(data.meta().units);
  const Vertices template_metres = data.template_mesh().V * to_metres;
  const Eigen::Vector3d facing = facing_axis(template_metres), up = long_axis(template_metres);
  nlohmann::json description = options_json(options, data, facing, up);
  const std::vector<Eigen::Vector3f> albedo = template_colour_chart(data.template_mesh().V);

  const std::string description_path = (fs::path(out_dir) / "images.json").string();
  if (fs::exists(description_path)) {
    nlohmann::json existing = read_json(description_path);
    existing.erase("complete");
    if (existing != description)
      throw Error(out_dir, "holds images rendered with other options or from another dataset; remove it or choose another folder");
  }
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "train", ec);
  fs::create_directories(fs::path(out_dir) / "test", ec);
  if (ec) throw Error(out_dir, "cannot create the folder: " + ec.message());
  description["complete"] = false;
  write_json(description_path, description);

  const NpyArray* splits[2] = {&data.train(), &data.test()};
  const char* split_names[2] = {"train", "test"};
  auto count = [&](const NpyArray& split) {
    return options.max_samples > 0 ? std::min<int64_t>(split.samples(), options.max_samples) : split.samples();
  };
  RenderReport report;
  const long long total = (count(data.train()) + count(data.test())) * options.views;
  for (int s = 0; s < 2; ++s) {
    nlohmann::json cameras = nlohmann::json::array();
    for (int64_t sample = 0; sample < count(*splits[s]); ++sample) {
      const Scene scene{splits[s]->sample_vertices(sample) * to_metres, &data.template_mesh().F, &albedo};
      for (int view = 0; view < options.views; ++view) {
        const std::string name = image_name(sample, view);
        bool rendered = false;
        nlohmann::json record = render_one(scene, options, facing, up, image_seed(options.seed, s, sample, view),
                                           (fs::path(out_dir) / split_names[s] / name).string(), rendered);
        record["file"] = name;
        record["sample"] = sample;
        record["view"] = view;
        cameras.push_back(std::move(record));
        report.images += 1;
        report.rendered += rendered;
        if (!progress.update(report.images, total, split_names[s])) throw Cancelled();
      }
    }
    write_json((fs::path(out_dir) / split_names[s] / "cameras.json").string(), cameras);
  }
  description["complete"] = true;
  write_json(description_path, description);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

ImageSet ImageSet::open(const std::string& dir) {
  const std::string description_path = (fs::path(dir) / "images.json").string();
  if (!fs::exists(description_path))
    throw Error(dir, "not an image set (no images.json; demea data render writes one)");
  ImageSet set;
  set.dir = dir;
  set.description = read_json(description_path);
  try {
    if (set.description.at("format").get<std::string>() != kFormat)
      throw Error(description_path, "not a DEMEA image set (format is not demea-images)");
    if (set.description.at("version").get<int>() > kVersion)
      throw Error(description_path, "the image set's version is newer than this DEMEA reads; update DEMEA");
    if (!set.description.value("complete", false))
      throw Error(description_path, "the image set is incomplete (demea data render is still running or stopped part-way; running it again completes the set)");
    set.modality = parse_modality(set.description.at("modality").get<std::string>());
    set.size = set.description.at("size").get<int>();
    for (const char* split : {"train", "test"}) {
      const std::string cameras_path = (fs::path(dir) / split / "cameras.json").string();
      auto& entries = std::string(split) == "train" ? set.train : set.test;
      for (const auto& record : read_json(cameras_path))
        entries.push_back({(fs::path(dir) / split / record.at("file").get<std::string>()).string(),
                           record.at("sample").get<int64_t>(), record.at("view").get<int>()});
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(description_path, std::string("malformed image set: ") + e.what());
  }
  return set;
}

std::vector<float> load_network_input(const std::string& path, Modality modality, int size,
                                      DepthNormalisation normalisation) {
  if (modality == Modality::Rgb) return network_rgb_input(read_rgb_png(path), size);
  return network_depth_input(read_depth_png(path), size, normalisation);
}

}  // namespace demea::render
