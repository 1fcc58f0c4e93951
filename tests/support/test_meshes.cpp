#include "test_meshes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

namespace demea::testing {
namespace {

using Point = Eigen::RowVector3d;
using Triangle = Eigen::RowVector3i;

TriMesh to_mesh(const std::vector<Point>& points, const std::vector<Triangle>& triangles) {
  TriMesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  mesh.F.resize(static_cast<Eigen::Index>(triangles.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) mesh.V.row(static_cast<Eigen::Index>(i)) = points[i];
  for (size_t i = 0; i < triangles.size(); ++i)
    mesh.F.row(static_cast<Eigen::Index>(i)) = triangles[i];
  return mesh;
}

// Smooth, deterministic radial factor; asymmetric in every axis so no two regions look alike.
double bump(const Point& unit_direction) {
  const double x = unit_direction.x(), y = unit_direction.y(), z = unit_direction.z();
  return 1.0 + 0.12 * std::sin(2.0 * x + 0.7) * std::cos(3.0 * y - 0.4) +
         0.07 * std::cos(4.0 * z + 1.3 * x) + 0.05 * std::sin(5.0 * y * z + 0.2);
}

}  // namespace

TriMesh grid(int nx, int ny) {
  if (nx < 1 || ny < 1) throw std::invalid_argument("grid needs nx, ny >= 1");
  std::vector<Point> points;
  std::vector<Triangle> triangles;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      points.emplace_back(static_cast<double>(i) / nx, static_cast<double>(j) / ny, 0.0);
  const auto id = [nx](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
  return to_mesh(points, triangles);
}

TriMesh icosphere(int subdivisions) {
  if (subdivisions < 0) throw std::invalid_argument("icosphere needs subdivisions >= 0");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Point> points = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                               {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                               {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Point& p : points) p.normalize();
  std::vector<Triangle> triangles = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoint_of_edge;
    const auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto found = midpoint_of_edge.find(key);
      if (found != midpoint_of_edge.end()) return found->second;
      points.push_back((points[a] + points[b]).normalized());
      const int index = static_cast<int>(points.size()) - 1;
      midpoint_of_edge.emplace(key, index);
      return index;
    };
    std::vector<Triangle> finer;
    finer.reserve(triangles.size() * 4);
    for (const Triangle& tri : triangles) {
      const int ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]),
                ca = midpoint(tri[2], tri[0]);
      finer.emplace_back(tri[0], ab, ca);
      finer.emplace_back(tri[1], bc, ab);
      finer.emplace_back(tri[2], ca, bc);
      finer.emplace_back(ab, bc, ca);
    }
    triangles = std::move(finer);
  }
  return to_mesh(points, triangles);
}

TriMesh lumpy_sphere(int subdivisions) {
  TriMesh mesh = icosphere(subdivisions);
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    const Point direction = mesh.V.row(i);
    mesh.V.row(i) = direction * bump(direction);
  }
  return mesh;
}

TriMesh two_components() {
  const TriMesh sphere = icosphere(1);
  const TriMesh plane = grid(4, 4);
  TriMesh mesh;
  mesh.V.resize(sphere.V.rows() + plane.V.rows(), 3);
  mesh.F.resize(sphere.F.rows() + plane.F.rows(), 3);
  mesh.V.topRows(sphere.V.rows()) = sphere.V;
  mesh.V.bottomRows(plane.V.rows()) = plane.V.rowwise() + Point(3.0, 0.0, 0.0);
  mesh.F.topRows(sphere.F.rows()) = sphere.F;
  mesh.F.bottomRows(plane.F.rows()) = plane.F.array() + sphere.num_vertices();
  return mesh;
}

TriMesh body_like(int target_vertices) {
  if (target_vertices < 100) throw std::invalid_argument("body_like needs >= 100 vertices");
  // Rings run pole to pole (about twice as many as segments: the shape is elongated).
  const int segments = std::max(8, static_cast<int>(std::sqrt((target_vertices - 2) / 2.0)));
  const int rings = (target_vertices - 2) / segments;
  const double pi = std::acos(-1.0);

  // Elongated capsule-ish surface: radius profile flattened near the equator, height 3.4.
  const auto surface = [&](double theta, double phi) {
    const double s = std::sin(theta), c = std::cos(theta);
    const double radial = std::pow(std::abs(s), 0.6);
    const Point direction(s * std::cos(phi), s * std::sin(phi), c);
    const Point base(0.55 * radial * std::cos(phi), 0.42 * radial * std::sin(phi), 1.7 * c);
    return Point(base * bump(direction));
  };

  std::vector<Point> points;
  std::vector<Triangle> triangles;
  points.push_back(surface(0.0, 0.0));
  for (int r = 1; r <= rings; ++r)
    for (int s = 0; s < segments; ++s)
      points.push_back(surface(pi * r / (rings + 1), 2.0 * pi * s / segments));
  points.push_back(surface(pi, 0.0));
  const int north = 0, south = static_cast<int>(points.size()) - 1;
  const auto ring_vertex = [segments](int r, int s) { return 1 + (r - 1) * segments + s % segments; };

  for (int s = 0; s < segments; ++s) triangles.emplace_back(north, ring_vertex(1, s), ring_vertex(1, s + 1));
  for (int r = 1; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const int a = ring_vertex(r, s), b = ring_vertex(r, s + 1);
      const int c = ring_vertex(r + 1, s), d = ring_vertex(r + 1, s + 1);
      triangles.emplace_back(a, c, d);
      triangles.emplace_back(a, d, b);
    }
  }
  for (int s = 0; s < segments; ++s)
    triangles.emplace_back(south, ring_vertex(rings, s + 1), ring_vertex(rings, s));

  // The remaining vertices come from 1-to-3 centroid splits of faces spread evenly over the list
  // (distinct faces, since fewer than `segments` splits are needed and there are 2*rings*segments).
  const int missing = target_vertices - static_cast<int>(points.size());
  const size_t original_faces = triangles.size();
  for (int k = 0; k < missing; ++k) {
    const size_t f = static_cast<size_t>((k + 0.5) * static_cast<double>(original_faces) / missing);
    const Triangle tri = triangles[f];
    points.push_back((points[tri[0]] + points[tri[1]] + points[tri[2]]) / 3.0);
    const int m = static_cast<int>(points.size()) - 1;
    triangles[f] = Triangle(tri[0], tri[1], m);
    triangles.emplace_back(tri[1], tri[2], m);
    triangles.emplace_back(tri[2], tri[0], m);
  }
  return to_mesh(points, triangles);
}

TriMesh multi_part_character(int parts, int total_vertices) {
  std::vector<TriMesh> pieces = {body_like(total_vertices * 6 / 10)};
  const int each = std::max(12, (total_vertices - pieces.front().num_vertices()) / std::max(1, parts - 1));
  for (int p = 1; p < parts; ++p) {
    TriMesh piece;
    if (p % 2 == 1) {
      piece = body_like(each);
      piece.V *= 0.2;
    } else {
      const int side = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(each))) - 1);
      piece = grid(side, side);
    }
    const double angle = 2.0 * 3.141592653589793 * p / parts;
    piece.V.rowwise() += Point(1.5 * std::cos(angle), 1.5 * std::sin(angle), 0.3 * p);
    pieces.push_back(piece);
  }
  return concatenate(pieces);
}

TriMesh concatenate(const std::vector<TriMesh>& meshes) {
  TriMesh mesh;
  int vertices = 0, faces = 0;
  for (const TriMesh& m : meshes) {
    vertices += m.num_vertices();
    faces += m.num_faces();
  }
  mesh.V.resize(vertices, 3);
  mesh.F.resize(faces, 3);
  vertices = faces = 0;
  for (const TriMesh& m : meshes) {
    mesh.V.middleRows(vertices, m.num_vertices()) = m.V;
    mesh.F.middleRows(faces, m.num_faces()) = m.F.array() + vertices;
    vertices += m.num_vertices();
    faces += m.num_faces();
  }
  return mesh;
}

std::string human_blend_path() { return "/usr/share/assimp/models/BLEND/HUMAN.blend"; }

}  // namespace demea::testing
