#include "render/png_codec.hpp"

#include <png.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace demea::render::detail {

namespace {

struct ErrorText {
  char text[256];
};

void on_error(png_structp png, png_const_charp message) {
  auto* error = static_cast<ErrorText*>(png_get_error_ptr(png));
  std::snprintf(error->text, sizeof(error->text), "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

struct WriteBuffer {
  std::vector<uint8_t>* bytes;
};

void write_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* buffer = static_cast<WriteBuffer*>(png_get_io_ptr(png));
  buffer->bytes->insert(buffer->bytes->end(), data, data + length);
}

void flush_nothing(png_structp) {}

struct ReadBuffer {
  const uint8_t* data;
  size_t size, position;
};

void read_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* buffer = static_cast<ReadBuffer*>(png_get_io_ptr(png));
  if (buffer->size - buffer->position < length) png_error(png, "the file ends early (truncated)");
  std::memcpy(data, buffer->data + buffer->position, length);
  buffer->position += length;
}

bool host_is_little_endian() {
  const uint16_t one = 1;
  uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Plain data only from here to the longjmp target.
bool encode_rows(png_bytep* rows, int width, int height, int channels, int bit_depth, WriteBuffer* buffer,
                 ErrorText* error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, buffer, write_bytes, flush_nothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bit_depth,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16 && host_is_little_endian()) png_set_swap(png);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// What decode_rows fills in; it lives in the caller's frame, so a longjmp leaves it intact.
struct DecodeState {
  png_uint_32 width, height;
  int bit_depth, colour_type, channels;
  size_t row_bytes;
  uint8_t* pixels;
  png_bytep* rows;
};

bool decode_rows(ReadBuffer* buffer, ErrorText* error, DecodeState* facts) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, error, on_error, on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    std::free(facts->rows);
    std::free(facts->pixels);
    facts->rows = nullptr;
    facts->pixels = nullptr;
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, buffer, read_bytes);
  png_read_info(png, info);
  facts->width = png_get_image_width(png, info);
  facts->height = png_get_image_height(png, info);
  facts->colour_type = png_get_color_type(png, info);
  if (facts->width > 16384 || facts->height > 16384) png_error(png, "the image is larger than 16384 x 16384 pixels");
  if (facts->colour_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (facts->colour_type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_bit_depth(png, info) == 16 && host_is_little_endian()) png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  facts->bit_depth = png_get_bit_depth(png, info);
  facts->channels = png_get_channels(png, info);
  facts->row_bytes = png_get_rowbytes(png, info);
  facts->pixels = static_cast<uint8_t*>(std::malloc(facts->row_bytes * facts->height));
  facts->rows = static_cast<png_bytep*>(std::malloc(sizeof(png_bytep) * facts->height));
  if (!facts->pixels || !facts->rows) png_error(png, "out of memory");
  for (png_uint_32 r = 0; r < facts->height; ++r) facts->rows[r] = facts->pixels + r * facts->row_bytes;
  png_read_image(png, facts->rows);
  png_read_end(png, nullptr);
  std::free(facts->rows);
  facts->rows = nullptr;
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

bool encode_png(const void* pixels, int width, int height, int channels, int bit_depth, std::vector<uint8_t>& png,
                std::string& error) {
  const size_t row_bytes = static_cast<size_t>(width) * static_cast<size_t>(channels) * static_cast<size_t>(bit_depth / 8);
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  for (size_t r = 0; r < rows.size(); ++r)
    rows[r] = const_cast<png_bytep>(static_cast<const uint8_t*>(pixels) + r * row_bytes);
  png.clear();
  WriteBuffer buffer{&png};
  ErrorText text{};
  if (encode_rows(rows.data(), width, height, channels, bit_depth, &buffer, &text)) return true;
  error = text.text[0] ? text.text : "libpng could not start";
  return false;
}

bool decode_png(const std::vector<uint8_t>& bytes, DecodedPng& image, std::string& error) {
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
    error = "not a PNG file (no PNG signature)";
    return false;
  }
  ReadBuffer buffer{bytes.data(), bytes.size(), 0};
  ErrorText text{};
  DecodeState facts{};
  if (!decode_rows(&buffer, &text, &facts)) {
    error = text.text[0] ? text.text : "libpng could not start";
    return false;
  }
  image.width = static_cast<int>(facts.width);
  image.height = static_cast<int>(facts.height);
  image.channels = facts.channels;
  image.bit_depth = facts.bit_depth;
  image.colour_type = facts.colour_type;
  image.pixels.assign(facts.pixels, facts.pixels + facts.row_bytes * facts.height);
  std::free(facts.pixels);
  return true;
}

}  // namespace demea::render::detail
