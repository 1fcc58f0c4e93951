#include "demea/render/sensor_noise.hpp"

#include <algorithm>
#include <cmath>

#include "demea/core/error.hpp"
#include "render/random_draws.hpp"

namespace demea::render {

const char* sensor_noise_name(SensorNoise noise) { return noise == SensorNoise::None ? "none" : "kinect"; }

SensorNoise parse_sensor_noise(const std::string& name) {
  for (auto n : {SensorNoise::None, SensorNoise::Kinect})
    if (name == sensor_noise_name(n)) return n;
  throw Error("unknown sensor noise '" + name + "' (expected none or kinect)");
}

void add_kinect_noise(DepthImage& depth, const std::vector<float>& view_cosines, std::mt19937_64& rng) {
  if (view_cosines.size() != depth.metres.size()) throw Error("add_kinect_noise: the view cosines do not match the image");
  const double cos60 = 0.5, cos80 = std::cos(80.0 * M_PI / 180.0);
  for (size_t i = 0; i < depth.metres.size(); ++i) {
    double z = depth.metres[i];
    if (!(z > 0)) continue;
    // Every measured pixel takes the same two draws, so one pixel's fate never shifts another's.
    const double drop = detail::uniform01(rng), noise = detail::gaussian(rng);
    const double drop_probability = std::clamp((cos60 - view_cosines[i]) / (cos60 - cos80), 0.0, 1.0);
    if (drop < drop_probability) {
      depth.metres[i] = 0.0f;
      continue;
    }
    z += (0.0012 + 0.0019 * (z - 0.4) * (z - 0.4)) * noise;
    const double step = 2.85e-3 * z * z;
    z = std::round(z / step) * step;
    depth.metres[i] = static_cast<float>(std::max(0.0, z));
  }
}

}  // namespace demea::render
