// Native PLY reader (ascii, binary little and big endian) and the binary little-endian writer.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "demea/core/error.hpp"
#include "mesh_io_formats.hpp"
#include "demea/io/byte_order.hpp"

namespace demea::detail {
namespace {

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool type_from_name(std::string_view name, Type* type) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::Int8},     {"int8", Type::Int8},       {"uchar", Type::UInt8},
      {"uint8", Type::UInt8},   {"short", Type::Int16},     {"int16", Type::Int16},
      {"ushort", Type::UInt16}, {"uint16", Type::UInt16},   {"int", Type::Int32},
      {"int32", Type::Int32},   {"uint", Type::UInt32},     {"uint32", Type::UInt32},
      {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64},
      {"float64", Type::Float64}};
  for (const auto& [text, value] : names) {
    if (name == text) {
      *type = value;
      return true;
    }
  }
  return false;
}

size_t type_size(Type type) {
  switch (type) {
    case Type::Int8: case Type::UInt8: return 1;
    case Type::Int16: case Type::UInt16: return 2;
    case Type::Int32: case Type::UInt32: case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 8;
}

struct Property {
  std::string name;
  Type type = Type::Float32;
  bool is_list = false;
  Type count_type = Type::UInt8;
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> properties;
};

enum class Encoding { Ascii, BinaryLittle, BinaryBig };

// Reads values one at a time from the body in the file's encoding.
class BodyReader {
 public:
  BodyReader(const std::string& path, std::string_view body, Encoding encoding)
      : path_(path), body_(body), encoding_(encoding) {}

  double read(Type type, const std::string& element) {
    return encoding_ == Encoding::Ascii ? read_ascii(element) : read_binary(type, element);
  }
  size_t remaining() const { return body_.size() - position_; }

 private:
  double read_ascii(const std::string& element) {
    const size_t start = body_.find_first_not_of(" \t\r\n", position_);
    if (start == std::string_view::npos) throw Error(path_, "file ends early in element '" + element + "'");
    size_t end = body_.find_first_of(" \t\r\n", start);
    if (end == std::string_view::npos) end = body_.size();
    position_ = end;
    double value = 0;
    const std::string_view token = body_.substr(start, end - start);
    if (!parse_double(token, &value))
      throw Error(path_, "'" + std::string(token) + "' in element '" + element + "' is not a number");
    return value;
  }

  double read_binary(Type type, const std::string& element) {
    const size_t size = type_size(type);
    if (remaining() < size) throw Error(path_, "file ends early in element '" + element + "'");
    unsigned char bytes[8];
    std::memcpy(bytes, body_.data() + position_, size);
    position_ += size;
    if ((encoding_ == Encoding::BinaryLittle) != host_is_little_endian()) {
      for (size_t k = 0; k < size / 2; ++k) std::swap(bytes[k], bytes[size - 1 - k]);
    }
    switch (type) {
      case Type::Int8: { int8_t v; std::memcpy(&v, bytes, 1); return v; }
      case Type::UInt8: { uint8_t v; std::memcpy(&v, bytes, 1); return v; }
      case Type::Int16: { int16_t v; std::memcpy(&v, bytes, 2); return v; }
      case Type::UInt16: { uint16_t v; std::memcpy(&v, bytes, 2); return v; }
      case Type::Int32: { int32_t v; std::memcpy(&v, bytes, 4); return v; }
      case Type::UInt32: { uint32_t v; std::memcpy(&v, bytes, 4); return v; }
      case Type::Float32: { float v; std::memcpy(&v, bytes, 4); return v; }
      case Type::Float64: { double v; std::memcpy(&v, bytes, 8); return v; }
    }
    return 0;
  }

  const std::string& path_;
  std::string_view body_;
  Encoding encoding_;
  size_t position_ = 0;
};

struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  size_t body_offset = 0;
};

Header parse_header(const std::string& path, std::string_view content) {
  if (content.substr(0, 3) != "ply") throw Error(path, "not a PLY file (missing 'ply' magic)");
  const size_t end = content.find("end_header");
  if (end == std::string_view::npos) throw Error(path, "PLY header has no end_header");
  Header header;
  size_t body = content.find('\n', end);
  header.body_offset = body == std::string_view::npos ? content.size() : body + 1;
  std::vector<std::string_view> tokens;
  bool format_seen = false;
  size_t start = 0;
  while (start < end) {
    size_t stop = content.find('\n', start);
    if (stop == std::string_view::npos || stop > end) stop = end;  // "end_header" on the line's end
    std::string_view line = content.substr(start, stop - start);
    start = stop + 1;
    split_whitespace(line, &tokens);
    while (!tokens.empty() && !tokens.back().empty() && tokens.back().back() == '\r') {
      tokens.back().remove_suffix(1);
      if (tokens.back().empty()) tokens.pop_back();
    }
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info" || tokens[0] == "ply") continue;
    if (tokens[0] == "format" && tokens.size() >= 2) {
      format_seen = true;
      if (tokens[1] == "ascii") header.encoding = Encoding::Ascii;
      else if (tokens[1] == "binary_little_endian") header.encoding = Encoding::BinaryLittle;
      else if (tokens[1] == "binary_big_endian") header.encoding = Encoding::BinaryBig;
      else throw Error(path, "unknown PLY format '" + std::string(tokens[1]) + "'");
    } else if (tokens[0] == "element" && tokens.size() == 3) {
      Element element;
      element.name = std::string(tokens[1]);
      if (!parse_long(tokens[2], &element.count) || element.count < 0)
        throw Error(path, "bad count for PLY element '" + element.name + "'");
      header.elements.push_back(element);
    } else if (tokens[0] == "property" && !header.elements.empty()) {
      Property property;
      const bool list = tokens.size() == 5 && tokens[1] == "list";
      if (list) {
        property.is_list = true;
        if (!type_from_name(tokens[2], &property.count_type) || !type_from_name(tokens[3], &property.type))
          throw Error(path, "unknown PLY list types in '" + std::string(line) + "'");
        property.name = std::string(tokens[4]);
      } else if (tokens.size() == 3 && type_from_name(tokens[1], &property.type)) {
        property.name = std::string(tokens[2]);
      } else {
        throw Error(path, "bad PLY property line '" + std::string(line) + "'");
      }
      header.elements.back().properties.push_back(property);
    } else if (tokens[0] == "element" || tokens[0] == "property") {
      throw Error(path, "bad PLY header line '" + std::string(line) + "'");
    }  // any other line is free text some exporters leave in the header
  }
  if (!format_seen) throw Error(path, "PLY header has no format line");
  return header;
}

}  // namespace

TriMesh read_ply(const std::string& path, std::string_view content) {
  const Header header = parse_header(path, content);
  BodyReader reader(path, content.substr(header.body_offset), header.encoding);
  std::vector<double> coordinates;
  std::vector<Eigen::RowVector3i> triangles;
  std::vector<int> polygon;
  long long vertex_count = -1;
  for (const Element& element : header.elements) {
    // Smallest size of one item: its scalars and list counts (binary), two characters a value (ascii).
    size_t least_bytes = 0;
    for (const Property& p : element.properties)
      least_bytes += header.encoding == Encoding::Ascii ? 2 : type_size(p.is_list ? p.count_type : p.type);
    if (static_cast<double>(element.count) * static_cast<double>(least_bytes) >
        static_cast<double>(reader.remaining()))
      throw Error(path, "header promises " + std::to_string(element.count) + " items of '" + element.name +
                            "', more than the file holds");
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    int x_index = -1, y_index = -1, z_index = -1, face_list = -1;
    for (size_t k = 0; k < element.properties.size(); ++k) {
      const Property& p = element.properties[k];
      const int slot = static_cast<int>(k);
      if (is_vertex && !p.is_list && p.name == "x") x_index = slot;
      if (is_vertex && !p.is_list && p.name == "y") y_index = slot;
      if (is_vertex && !p.is_list && p.name == "z") z_index = slot;
      if (is_face && p.is_list && face_list < 0 && (p.name == "vertex_indices" || p.name == "vertex_index"))
        face_list = slot;
    }
    if (is_vertex) {
      if (x_index < 0 || y_index < 0 || z_index < 0) throw Error(path, "PLY vertex element lacks x, y or z");
      vertex_count = element.count;
      coordinates.resize(static_cast<size_t>(element.count) * 3);
    }
    if (element.properties.empty()) continue;  // items of nothing: no bytes to read, however many
    for (long long item = 0; item < element.count; ++item) {
      polygon.clear();
      for (size_t k = 0; k < element.properties.size(); ++k) {
        const Property& p = element.properties[k];
        const int slot = static_cast<int>(k);
        if (!p.is_list) {
          const double value = reader.read(p.type, element.name);
          const int axis = slot == x_index ? 0 : slot == y_index ? 1 : slot == z_index ? 2 : -1;
          if (!is_vertex || axis < 0) continue;
          if (!std::isfinite(value))
            throw Error(path, "vertex " + std::to_string(item) + " has a NaN or infinite coordinate");
          coordinates[static_cast<size_t>(item) * 3 + static_cast<size_t>(axis)] = value;
          continue;
        }
        const double count = reader.read(p.count_type, element.name);
        if (!(count >= 0) || count > static_cast<double>(reader.remaining()))
          throw Error(path, "bad list length in element '" + element.name + "'");
        for (long long c = 0; c < static_cast<long long>(count); ++c) {
          const double index = reader.read(p.type, element.name);
          if (slot != face_list) continue;
          if (vertex_count < 0) throw Error(path, "PLY faces come before the vertices");
          if (!(index >= 0 && index < static_cast<double>(vertex_count)))
            throw Error(path, "face " + std::to_string(item) + " uses vertex index " + std::to_string(index) +
                                  ", out of range (" + std::to_string(vertex_count) + " vertices)");
          polygon.push_back(static_cast<int>(index));
        }
      }
      for (size_t k = 1; k + 1 < polygon.size(); ++k)
        triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
    }
  }
  if (vertex_count < 0) throw Error(path, "PLY file has no vertex element");
  TriMesh mesh;
  mesh.V = Eigen::Map<const Vertices>(coordinates.data(), static_cast<Eigen::Index>(vertex_count), 3);
  mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (size_t f = 0; f < triangles.size(); ++f) mesh.F.row(static_cast<Eigen::Index>(f)) = triangles[f];
  return mesh;
}

void write_ply(std::ostream& out, const TriMesh& mesh) {
  out << "ply\nformat binary_little_endian 1.0\ncomment written by DEMEA Studio\n"
      << "element vertex " << mesh.num_vertices() << "\nproperty double x\nproperty double y\nproperty double z\n"
      << "element face " << mesh.num_faces() << "\nproperty list uchar int vertex_indices\nend_header\n";
  const bool swap = !host_is_little_endian();
  const auto put = [&](const void* value, size_t size) {
    unsigned char bytes[8];
    std::memcpy(bytes, value, size);
    if (swap) {
      for (size_t k = 0; k < size / 2; ++k) std::swap(bytes[k], bytes[size - 1 - k]);
    }
    out.write(reinterpret_cast<const char*>(bytes), static_cast<std::streamsize>(size));
  };
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) put(&mesh.V(i, k), 8);
  const uint8_t three = 3;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    put(&three, 1);
    for (int k = 0; k < 3; ++k) {
      const int32_t index = mesh.F(f, k);
      put(&index, 4);
    }
  }
}

}  // namespace demea::detail
