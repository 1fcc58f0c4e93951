// Native OBJ and OFF readers (demea/io/mesh_codecs.hpp says why they are not left to Assimp).
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "demea/core/error.hpp"
#include "mesh_io_formats.hpp"

namespace demea::detail {
namespace {

std::string line_prefix(size_t line_number) { return "line " + std::to_string(line_number) + ": "; }

// Calls visit(line, number) for each line (any of \n, \r\n, \r endings), comments removed.
template <typename Visit>
void for_each_line(std::string_view content, Visit visit) {
  size_t number = 0, start = 0;
  while (start < content.size()) {
    size_t end = content.find_first_of("\r\n", start);
    if (end == std::string_view::npos) end = content.size();
    std::string_view line = content.substr(start, end - start);
    const size_t comment = line.find('#');
    if (comment != std::string_view::npos) line = line.substr(0, comment);
    visit(line, ++number);
    start = end + 1;
    if (end + 1 < content.size() && content[end] == '\r' && content[end + 1] == '\n') ++start;
  }
}

using Triangles = std::vector<Eigen::RowVector3i>;

void add_fan(const std::vector<int>& polygon, Triangles* triangles) {
  for (size_t k = 1; k + 1 < polygon.size(); ++k)
    triangles->emplace_back(polygon[0], polygon[k], polygon[k + 1]);
}

TriMesh assemble(const std::vector<double>& coordinates, const Triangles& triangles) {
  TriMesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(coordinates.size() / 3), 3);
  for (size_t i = 0; i < coordinates.size(); ++i) mesh.V.data()[i] = coordinates[i];
  mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (size_t f = 0; f < triangles.size(); ++f) mesh.F.row(static_cast<Eigen::Index>(f)) = triangles[f];
  return mesh;
}

// Reads three finite coordinates from tokens[first..first+2].
void read_position(const std::string& path, size_t line_number, const std::vector<std::string_view>& tokens,
                   size_t first, std::vector<double>* coordinates) {
  if (tokens.size() < first + 3)
    throw Error(path, line_prefix(line_number) + "a vertex needs three coordinates");
  for (size_t k = first; k < first + 3; ++k) {
    double value = 0;
    if (!parse_double(tokens[k], &value))
      throw Error(path, line_prefix(line_number) + "'" + std::string(tokens[k]) + "' is not a number");
    if (!std::isfinite(value))
      throw Error(path, line_prefix(line_number) + "coordinate is NaN or infinite");
    coordinates->push_back(value);
  }
}

}  // namespace

bool parse_double(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *value);
  return error == std::errc() && end == token.data() + token.size();
}

bool parse_long(std::string_view token, long long* value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *value);
  return error == std::errc() && end == token.data() + token.size();
}

void split_whitespace(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  size_t start = line.find_first_not_of(" \t\f\v");
  while (start != std::string_view::npos) {
    size_t end = line.find_first_of(" \t\f\v", start);
    if (end == std::string_view::npos) end = line.size();
    tokens->push_back(line.substr(start, end - start));
    start = line.find_first_not_of(" \t\f\v", end);
  }
}

TriMesh read_obj(const std::string& path, std::string_view content) {
  std::vector<double> coordinates;
  Triangles triangles;
  std::vector<std::string_view> tokens;
  std::vector<int> polygon;
  std::vector<size_t> face_lines;  // line of each triangle, for late range errors
  for_each_line(content, [&](std::string_view line, size_t number) {
    split_whitespace(line, &tokens);
    if (tokens.empty()) return;
    if (tokens[0] == "v") {
      read_position(path, number, tokens, 1, &coordinates);
    } else if (tokens[0] == "f") {
      polygon.clear();
      const long long defined = static_cast<long long>(coordinates.size() / 3);
      for (size_t k = 1; k < tokens.size(); ++k) {
        const std::string_view corner = tokens[k].substr(0, tokens[k].find('/'));
        long long index = 0;
        if (!parse_long(corner, &index) || index == 0)
          throw Error(path, line_prefix(number) + "bad face index '" + std::string(tokens[k]) + "'");
        index = index < 0 ? defined + index : index - 1;  // negative indices count back
        if (index < 0 || index > 2147483647LL)
          throw Error(path, line_prefix(number) + "face index " + std::string(corner) + " is out of range");
        polygon.push_back(static_cast<int>(index));
      }
      add_fan(polygon, &triangles);
      face_lines.resize(triangles.size(), number);
    }
  });
  const long long vertex_count = static_cast<long long>(coordinates.size() / 3);
  for (size_t f = 0; f < triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (triangles[f][k] >= vertex_count)
        throw Error(path, line_prefix(face_lines[f]) + "face index " + std::to_string(static_cast<long long>(triangles[f][k]) + 1) +
                              " is out of range (" + std::to_string(vertex_count) + " vertices)");
    }
  }
  return assemble(coordinates, triangles);
}

TriMesh read_off(const std::string& path, std::string_view content) {
  std::vector<std::string_view> tokens;
  std::vector<double> coordinates;
  Triangles triangles;
  std::vector<int> polygon;
  long long vertex_count = -1, face_count = -1, faces_read = 0;
  bool header_seen = false;
  for_each_line(content, [&](std::string_view line, size_t number) {
    split_whitespace(line, &tokens);
    if (tokens.empty()) return;
    size_t first = 0;
    if (!header_seen) {
      const std::string_view keyword = tokens[0];
      if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
        throw Error(path, "not an OFF file (first line must be OFF)");
      if (keyword != "OFF" && keyword != "COFF" && keyword != "NOFF" && keyword != "CNOFF")
        throw Error(path, "unsupported OFF variant '" + std::string(keyword) + "'");
      header_seen = true;
      first = 1;
      if (tokens.size() == 1) return;
    }
    if (vertex_count < 0) {
      if (tokens.size() < first + 2 || !parse_long(tokens[first], &vertex_count) ||
          !parse_long(tokens[first + 1], &face_count) || vertex_count < 0 || face_count < 0)
        throw Error(path, line_prefix(number) + "expected vertex and face counts");
      if (vertex_count > static_cast<long long>(content.size()) / 6)  // 6 bytes a vertex at least
        throw Error(path, "header promises " + std::to_string(vertex_count) + " vertices, more than the file holds");
      coordinates.reserve(static_cast<size_t>(vertex_count) * 3);
      return;
    }
    if (static_cast<long long>(coordinates.size() / 3) < vertex_count) {
      read_position(path, number, tokens, 0, &coordinates);
      return;
    }
    if (faces_read == face_count)
      throw Error(path, line_prefix(number) + "more data than the header's counts");
    long long corners = 0;
    if (!parse_long(tokens[0], &corners) || corners < 0 || tokens.size() < static_cast<size_t>(corners) + 1)
      throw Error(path, line_prefix(number) + "bad face (expected: count then that many indices)");
    polygon.clear();
    for (long long k = 1; k <= corners; ++k) {
      long long index = 0;
      if (!parse_long(tokens[static_cast<size_t>(k)], &index) || index < 0 || index >= vertex_count)
        throw Error(path, line_prefix(number) + "face index '" + std::string(tokens[static_cast<size_t>(k)]) +
                              "' is out of range (" + std::to_string(vertex_count) + " vertices)");
      polygon.push_back(static_cast<int>(index));
    }
    add_fan(polygon, &triangles);
    ++faces_read;
  });
  if (!header_seen) throw Error(path, "not an OFF file (first line must be OFF)");
  if (vertex_count < 0 || static_cast<long long>(coordinates.size() / 3) < vertex_count || faces_read < face_count)
    throw Error(path, "file ends before all vertices and faces promised by the header");
  return assemble(coordinates, triangles);
}

std::string read_mesh_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, "cannot open file for reading");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (content.rfind("\xFE\xFF", 0) == 0 || content.rfind("\xFF\xFE", 0) == 0)
    throw Error(path, "UTF-16 text is not supported (save the file as UTF-8)");
  if (content.rfind("\xEF\xBB\xBF", 0) == 0) content.erase(0, 3);
  return content;
}

}  // namespace demea::detail
