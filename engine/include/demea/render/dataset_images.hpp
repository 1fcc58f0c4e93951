#pragma once
// Rendering a dataset's meshes to images for the image-to-mesh networks (paper Sec. 3.5, 5.1, 5.2)
// and reading such an image set back. The layout (docs/reconstruction.md):
//   IMGDIR/images.json           what was rendered: modality, size, views, noise, seed, camera
//                                model, the dataset, "complete" once every image is written
//   IMGDIR/train/SSSSSS_VV.png   training sample S (index into train.npy) seen from view V
//   IMGDIR/test/SSSSSS_VV.png    test sample S (index into test.npy)
//   IMGDIR/{train,test}/cameras.json   per image: file, sample, view, intrinsics, rotation
//                                (world -> camera, row-major), translation (metres), light (RGB)
// Depth images are 16-bit greyscale PNGs in millimetres (0: no depth), RGB images 8-bit PNGs.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "demea/core/progress.hpp"
#include "demea/render/camera.hpp"
#include "demea/render/sensor_noise.hpp"

namespace demea::render {

enum class Modality { Depth, Rgb };
const char* modality_name(Modality modality);  // "depth", "rgb"
Modality parse_modality(const std::string& name);  // throws demea::Error naming the choices
int modality_channels(Modality modality);          // 1, 3

struct RenderOptions {
  Modality modality = Modality::Depth;
  int views = 1;  // images per mesh
  SensorNoise noise = SensorNoise::None;
  uint64_t seed = 0;
  ViewSampling sampling;  // sampling.size is the image size
  long long max_samples = 0;  // per split; 0: all
};

struct RenderReport {
  long long images = 0, rendered = 0;  // rendered < images when an interrupted run is continued
  double seconds = 0;
};

// Renders every train and test mesh of the dataset in `data_dir` from options.views random views
// into `out_dir` (created when missing). Each image's camera, light and noise come from a
// generator seeded by (seed, split, sample, view) alone, so the result does not depend on the
// order, and a run stopped part-way continues with the images it lacks when started again with
// the same options. Throws demea::Error when `out_dir` holds a set rendered with other options,
// and Cancelled when progress asks to stop.
RenderReport render_dataset(const std::string& data_dir, const std::string& out_dir, const RenderOptions& options,
                            const Progress& progress = {});

// One image of a set and the dataset sample it shows.
struct ImageEntry {
  std::string path;
  int64_t sample = 0;
  int view = 0;
};

// A complete image set (images.json with "complete": true). Throws demea::Error(path, ...) for a
// missing, incomplete or malformed set.
struct ImageSet {
  std::string dir;
  nlohmann::json description;  // images.json
  Modality modality = Modality::Depth;
  int size = 0;
  std::vector<ImageEntry> train, test;
  static ImageSet open(const std::string& dir);
};

// The image's pixels as network input: size x size (depth) or 3 x size x size (RGB) floats, from
// network_depth_input / network_rgb_input. Throws demea::Error(path, ...) for an unreadable image.
std::vector<float> load_network_input(const std::string& path, Modality modality, int size,
                                      DepthNormalisation normalisation);

}  // namespace demea::render
