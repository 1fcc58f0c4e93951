#pragma once
// libpng behind two plain functions. libpng reports errors by longjmp, which must not cross C++
// frames with destructors, so every libpng call sits in png_codec.cpp in frames of plain data.
#include <cstdint>
#include <string>
#include <vector>

namespace demea::render::detail {

// Encodes rows of `channels` (1 or 3) samples of `bit_depth` (8 or 16; 16-bit samples in host
// order) to PNG bytes. Returns false with `error` set when libpng fails.
bool encode_png(const void* pixels, int width, int height, int channels, int bit_depth,
                std::vector<uint8_t>& png, std::string& error);

struct DecodedPng {
  int width = 0, height = 0, channels = 0, bit_depth = 0;  // after expansion: 8 or 16 bits
  int colour_type = 0;                                     // PNG's, of the file
  std::vector<uint8_t> pixels;  // rows; 16-bit samples in host order
};
// Decodes PNG bytes, expanding palettes and grey below 8 bits to 8 bits. Returns false with
// `error` set for bytes that are not a whole PNG.
bool decode_png(const std::vector<uint8_t>& bytes, DecodedPng& image, std::string& error);

}  // namespace demea::render::detail
