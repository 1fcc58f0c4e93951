#pragma once
// Rendered images, their PNG files and what an image encoder takes as input (paper S.6).
#include <cstdint>
#include <string>
#include <vector>

#include "demea/render/raster.hpp"

namespace demea::render {

// Depth in metres per pixel, row-major; 0 means no measurement (background or a dropped pixel).
struct DepthImage {
  int width = 0, height = 0;
  std::vector<float> metres;
};

// 8-bit RGB, row-major, 3 bytes per pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

DepthImage depth_image(const Raster& raster);

// Lambertian shading of the covered pixels: albedo * (ambient + (1 - ambient) max(0, n.l)), the
// light direction `light` (unit, camera coordinates, pointing towards the light), the albedo a
// colour per vertex of F (linear RGB in [0, 1]) interpolated over each face; black background.
RgbImage shade_lambertian(const Raster& raster, const Faces& F, const std::vector<Eigen::Vector3f>& vertex_albedo,
                          const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3d& light,
                          double ambient = 0.15);

// A colour chart painted on the template, so that RGB images show which part of the surface is
// where: a gradient over the template's bounding box (red along x, green along y, blue along z, from
// 0.3 to 1) times an 8 x 8 x 8 checker of 1 and 0.7. The paper's cloth is textured; an untextured
// square sheet looks the same under its rotations and flips, and its images cannot say its pose.
std::vector<Eigen::Vector3f> template_colour_chart(const Vertices& template_V);

// Depth as a 16-bit greyscale PNG in millimetres (rounded, 0 = none, at most 65.535 m) and RGB as
// an 8-bit PNG, written atomically. Throws demea::Error(path, ...) on a write error.
void write_depth_png(const std::string& path, const DepthImage& depth);
void write_rgb_png(const std::string& path, const RgbImage& image);
// Reading them back: a depth PNG must be 16-bit greyscale; an RGB PNG may be 8-bit RGB, RGBA
// (alpha dropped), grey or grey+alpha (grey repeated). Throws demea::Error(path, ...) naming what
// is wrong for anything else (not a PNG, truncated, another bit depth).
DepthImage read_depth_png(const std::string& path);
RgbImage read_rgb_png(const std::string& path);

// How depth becomes network input. Range: the paper's rescaling of [0.3 m, 7 m] to [-1, 1]
// (pixels without depth become 1, the far end) and a bilinear resize to the network's size.
// BodyCrop (S.6, bodies): the foreground (pixels with depth) cropped tightly to a square around its
// bounding box, rescaled bilinearly to the network's size, range-normalised, with the mean
// foreground value subtracted and the background set to 2.
enum class DepthNormalisation { Range, BodyCrop };
const char* depth_normalisation_name(DepthNormalisation normalisation);  // "range", "body-crop"
// Throws demea::Error naming the choices for another name.
DepthNormalisation parse_depth_normalisation(const std::string& name);

constexpr double kNearDepthMetres = 0.3, kFarDepthMetres = 7.0;
// (d - 0.3) / 6.7 * 2 - 1, so 0.3 m -> -1 and 7 m -> 1.
inline float normalised_depth(double metres) {
  return static_cast<float>((metres - kNearDepthMetres) / (kFarDepthMetres - kNearDepthMetres) * 2.0 - 1.0);
}

// size x size floats, row-major.
std::vector<float> network_depth_input(const DepthImage& depth, int size, DepthNormalisation normalisation);
// 3 x size x size floats (channel-major), each channel rescaled from [0, 255] to [-1, 1].
std::vector<float> network_rgb_input(const RgbImage& image, int size);

// Bilinear resampling of `channels` planes of width x height (channel-major) to out_w x out_h, with
// pixel centres aligned (half-pixel convention); `sample_x0`, `sample_y0` and `extent` select the
// source square (in source pixels) that maps onto the output.
std::vector<float> resample_bilinear(const std::vector<float>& planes, int channels, int width, int height,
                                     double sample_x0, double sample_y0, double extent_x, double extent_y,
                                     int out_w, int out_h);

}  // namespace demea::render
