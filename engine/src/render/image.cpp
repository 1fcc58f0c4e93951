#include "demea/render/image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "demea/io/atomic_file.hpp"
#include "demea/core/error.hpp"
#include "render/png_codec.hpp"

namespace demea::render {

namespace {

std::vector<uint8_t> read_bytes(const std::string& path) {
  // A FIFO would block open() forever (issue 31's --monkey found it through Studio).
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error))
    throw Error(path, "is not a regular file (a folder, a FIFO or a device)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open the image");
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), {});
}

void write_png(const std::string& path, const void* pixels, int width, int height, int channels, int bit_depth) {
  if (width < 1 || height < 1) throw Error(path, "cannot write an empty image");
  std::vector<uint8_t> png;
  std::string error;
  if (!detail::encode_png(pixels, width, height, channels, bit_depth, png, error)) throw Error(path, "PNG encoding failed: " + error);
  write_file_atomically(path, [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size())); });
}

detail::DecodedPng decode(const std::string& path) {
  detail::DecodedPng image;
  std::string error;
  if (!detail::decode_png(read_bytes(path), image, error)) throw Error(path, error);
  return image;
}

uint16_t sample16(const detail::DecodedPng& image, size_t index) {
  uint16_t value = 0;
  std::memcpy(&value, image.pixels.data() + 2 * index, 2);
  return value;
}

// Resamples values with a mask: where at least half the source weight is foreground, the
// foreground-weighted mean (never blended with the background); elsewhere `background`.
std::vector<float> resample_masked(const std::vector<float>& values, const std::vector<float>& mask, int width,
                                   int height, double x0, double y0, double extent_x, double extent_y, int size, float background,
                                   std::vector<float>& out_mask) {
  std::vector<float> planes(values.size() * 2);
  for (size_t i = 0; i < values.size(); ++i) {
    planes[i] = values[i] * mask[i];
    planes[values.size() + i] = mask[i];
  }
  const auto resampled = resample_bilinear(planes, 2, width, height, x0, y0, extent_x, extent_y, size, size);
  const auto pixels = static_cast<size_t>(size) * static_cast<size_t>(size);
  std::vector<float> out(pixels, background);
  out_mask.assign(pixels, 0.0f);
  for (size_t i = 0; i < pixels; ++i) {
    const float weight = resampled[pixels + i];
    if (weight < 0.5f) continue;
    out[i] = resampled[i] / weight;
    out_mask[i] = 1.0f;
  }
  return out;
}

}  // namespace

DepthImage depth_image(const Raster& raster) { return {raster.width, raster.height, raster.depth}; }

RgbImage shade_lambertian(const Raster& raster, const Faces& F, const std::vector<Eigen::Vector3f>& vertex_albedo,
                          const std::vector<Eigen::Vector3f>& normals, const Eigen::Vector3d& light, double ambient) {
  RgbImage image{raster.width, raster.height, std::vector<uint8_t>(static_cast<size_t>(raster.pixels()) * 3, 0)};
  const Eigen::Vector3f l = light.normalized().cast<float>();
  for (size_t i = 0; i < static_cast<size_t>(raster.pixels()); ++i) {
    const int f = raster.face[i];
    if (f < 0) continue;
    Eigen::Vector3f albedo = Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) albedo += raster.barycentric[i][k] * vertex_albedo[static_cast<size_t>(F(f, k))];
    const float lit = static_cast<float>(ambient + (1 - ambient) * std::max(0.0f, normals[i].dot(l)));
    for (int c = 0; c < 3; ++c)
      image.rgb[3 * i + static_cast<size_t>(c)] =
          static_cast<uint8_t>(std::lround(std::clamp(albedo[c] * lit, 0.0f, 1.0f) * 255.0f));
  }
  return image;
}

std::vector<Eigen::Vector3f> template_colour_chart(const Vertices& template_V) {
  const Eigen::RowVector3d low = template_V.colwise().minCoeff(), extent = template_V.colwise().maxCoeff() - low;
  std::vector<Eigen::Vector3f> colours(static_cast<size_t>(template_V.rows()));
  for (Eigen::Index v = 0; v < template_V.rows(); ++v) {
    Eigen::Vector3d unit;
    int cells = 0;
    for (int c = 0; c < 3; ++c) {
      unit[c] = extent[c] > 0 ? (template_V(v, c) - low[c]) / extent[c] : 0.5;
      cells += static_cast<int>(std::floor(std::min(unit[c], 0.999) * 8));
    }
    const double checker = cells % 2 == 0 ? 1.0 : 0.7;
    colours[static_cast<size_t>(v)] = ((0.3 + 0.7 * unit.array()) * checker).cast<float>();
  }
  return colours;
}

void write_depth_png(const std::string& path, const DepthImage& depth) {
  std::vector<uint16_t> millimetres(depth.metres.size());
  for (size_t i = 0; i < millimetres.size(); ++i)
    millimetres[i] = static_cast<uint16_t>(std::lround(std::clamp(depth.metres[i] * 1000.0, 0.0, 65535.0)));
  write_png(path, millimetres.data(), depth.width, depth.height, 1, 16);
}

void write_rgb_png(const std::string& path, const RgbImage& image) {
  write_png(path, image.rgb.data(), image.width, image.height, 3, 8);
}

DepthImage read_depth_png(const std::string& path) {
  const auto image = decode(path);
  if (image.bit_depth != 16 || image.channels != 1)
    throw Error(path, "a depth image must be a 16-bit greyscale PNG in millimetres (this one has " +
                          std::to_string(image.channels) + " channel(s) of " + std::to_string(image.bit_depth) + " bits)");
  DepthImage depth{image.width, image.height, std::vector<float>(static_cast<size_t>(image.width) * static_cast<size_t>(image.height))};
  for (size_t i = 0; i < depth.metres.size(); ++i) depth.metres[i] = static_cast<float>(sample16(image, i) / 1000.0);
  return depth;
}

RgbImage read_rgb_png(const std::string& path) {
  const auto image = decode(path);
  if (image.bit_depth != 8)
    throw Error(path, "an RGB image must be an 8-bit PNG (this one has " + std::to_string(image.bit_depth) + " bits per sample)");
  RgbImage rgb{image.width, image.height, std::vector<uint8_t>(static_cast<size_t>(image.width) * static_cast<size_t>(image.height) * 3)};
  const int colour_channels = image.channels >= 3 ? 3 : 1;
  for (size_t i = 0; i < rgb.rgb.size() / 3; ++i)
    for (size_t c = 0; c < 3; ++c)
      rgb.rgb[3 * i + c] = image.pixels[i * static_cast<size_t>(image.channels) + (colour_channels == 3 ? c : 0)];
  return rgb;
}

const char* depth_normalisation_name(DepthNormalisation normalisation) {
  return normalisation == DepthNormalisation::Range ? "range" : "body-crop";
}

DepthNormalisation parse_depth_normalisation(const std::string& name) {
  for (auto n : {DepthNormalisation::Range, DepthNormalisation::BodyCrop})
    if (name == depth_normalisation_name(n)) return n;
  throw Error("unknown depth normalisation '" + name + "' (expected range or body-crop)");
}

std::vector<float> resample_bilinear(const std::vector<float>& planes, int channels, int width, int height,
                                     double sample_x0, double sample_y0, double extent_x, double extent_y, int out_w,
                                     int out_h) {
  std::vector<float> out(static_cast<size_t>(channels) * static_cast<size_t>(out_w) * static_cast<size_t>(out_h), 0.0f);
  const auto plane = static_cast<size_t>(width) * static_cast<size_t>(height);
  for (int y = 0; y < out_h; ++y) {
    const double sy = sample_y0 + (y + 0.5) * extent_y / out_h - 0.5;
    const int y_low = static_cast<int>(std::floor(sy));
    const double fy = sy - y_low;
    for (int x = 0; x < out_w; ++x) {
      const double sx = sample_x0 + (x + 0.5) * extent_x / out_w - 0.5;
      const int x_low = static_cast<int>(std::floor(sx));
      const double fx = sx - x_low;
      for (int c = 0; c < channels; ++c) {
        // Samples outside the source count as 0.
        const auto at = [&](int column, int row) -> double {
          if (column < 0 || row < 0 || column >= width || row >= height) return 0.0;
          return planes[static_cast<size_t>(c) * plane + static_cast<size_t>(row) * static_cast<size_t>(width) + static_cast<size_t>(column)];
        };
        const double value = (1 - fy) * ((1 - fx) * at(x_low, y_low) + fx * at(x_low + 1, y_low)) +
                             fy * ((1 - fx) * at(x_low, y_low + 1) + fx * at(x_low + 1, y_low + 1));
        out[static_cast<size_t>(c) * static_cast<size_t>(out_w) * static_cast<size_t>(out_h) +
            static_cast<size_t>(y) * static_cast<size_t>(out_w) + static_cast<size_t>(x)] = static_cast<float>(value);
      }
    }
  }
  return out;
}

std::vector<float> network_depth_input(const DepthImage& depth, int size, DepthNormalisation normalisation) {
  if (size < 1) throw Error("the network input size must be at least 1 pixel");
  std::vector<float> values(depth.metres.size()), mask(depth.metres.size());
  int low_x = depth.width, high_x = -1, low_y = depth.height, high_y = -1;
  for (size_t i = 0; i < depth.metres.size(); ++i) {
    if (!(depth.metres[i] > 0)) continue;
    values[i] = normalised_depth(depth.metres[i]);
    mask[i] = 1.0f;
    const int x = static_cast<int>(i % static_cast<size_t>(depth.width)), y = static_cast<int>(i / static_cast<size_t>(depth.width));
    low_x = std::min(low_x, x), high_x = std::max(high_x, x), low_y = std::min(low_y, y), high_y = std::max(high_y, y);
  }
  std::vector<float> out_mask;
  if (normalisation == DepthNormalisation::Range) {
    // A non-square image is stretched to the square input.
    return resample_masked(values, mask, depth.width, depth.height, 0, 0, depth.width, depth.height, size, 1.0f, out_mask);
  }
  constexpr float kBackground = 2.0f;
  if (high_x < 0) return std::vector<float>(static_cast<size_t>(size) * static_cast<size_t>(size), kBackground);
  const double side = std::max(high_x - low_x, high_y - low_y) + 1;
  const double x0 = 0.5 * (low_x + high_x + 1) - 0.5 * side, y0 = 0.5 * (low_y + high_y + 1) - 0.5 * side;
  auto out = resample_masked(values, mask, depth.width, depth.height, x0, y0, side, side, size, kBackground, out_mask);
  double sum = 0;
  size_t count = 0;
  for (size_t i = 0; i < out.size(); ++i)
    if (out_mask[i] > 0) sum += out[i], ++count;
  const auto mean = static_cast<float>(count ? sum / static_cast<double>(count) : 0.0);
  for (size_t i = 0; i < out.size(); ++i)
    if (out_mask[i] > 0) out[i] -= mean;
  return out;
}

std::vector<float> network_rgb_input(const RgbImage& image, int size) {
  if (size < 1) throw Error("the network input size must be at least 1 pixel");
  const auto plane = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  std::vector<float> planes(plane * 3);
  for (size_t i = 0; i < plane; ++i)
    for (size_t c = 0; c < 3; ++c) planes[c * plane + i] = image.rgb[3 * i + c] / 127.5f - 1.0f;
  return resample_bilinear(planes, 3, image.width, image.height, 0, 0, image.width, image.height, size, size);
}

}  // namespace demea::render
