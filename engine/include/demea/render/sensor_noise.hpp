#pragma once
// Sensor-like corruption of rendered depth, so that a depth-to-mesh network sees what a Kinect-type
// camera delivers (paper Sec. 5.2: augmentation lessens the domain gap to real depth).
#include <random>
#include <vector>

#include "demea/render/image.hpp"

namespace demea::render {

enum class SensorNoise { None, Kinect };
const char* sensor_noise_name(SensorNoise noise);  // "none", "kinect"
SensorNoise parse_sensor_noise(const std::string& name);  // throws demea::Error naming the choices

// The Kinect model applied to every measured pixel, in this order:
// - dropped (set to 0) with probability rising linearly from 0 at a view angle of 60 degrees to 1
//   at 80 degrees (view_cosines: 0.5 .. 0.17), where structured light returns nothing;
// - axial Gaussian noise of sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m (Nguyen, Izadi and Lovell
//   2012, Kinect v1);
// - quantisation to the disparity steps of a 1/8-pixel disparity: z rounded to multiples of
//   2.85e-3 z^2 m (Khoshelham and Elberink 2012), which then the PNG's millimetres round again.
// Deterministic for the generator's state.
void add_kinect_noise(DepthImage& depth, const std::vector<float>& view_cosines, std::mt19937_64& rng);

}  // namespace demea::render
