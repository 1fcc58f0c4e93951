#include "demea/render/raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace demea::render {

namespace {

constexpr double kNearestCornerMetres = 1e-3;

double edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (p.x() - a.x()) * (b.y() - a.y()) - (p.y() - a.y()) * (b.x() - a.x());
}

// The camera-space point seen through the centre of pixel `index` at depth z.
Eigen::Vector3d pixel_point(const Camera& camera, int index, double z) {
  const int column = index % camera.width, row = index / camera.width;
  return {(column + 0.5 - camera.cx) / camera.fx * z, (row + 0.5 - camera.cy) / camera.fy * z, z};
}

void draw_triangle(const Eigen::Vector3d (&p)[3], int face, const Camera& camera, Raster& raster) {
  const Eigen::Vector2d s[3] = {camera.project(p[0]), camera.project(p[1]), camera.project(p[2])};
  const double area = edge(s[0], s[1], s[2]);
  if (std::abs(area) < 1e-12) return;
  const double low_x = std::min({s[0].x(), s[1].x(), s[2].x()}), high_x = std::max({s[0].x(), s[1].x(), s[2].x()});
  const double low_y = std::min({s[0].y(), s[1].y(), s[2].y()}), high_y = std::max({s[0].y(), s[1].y(), s[2].y()});
  // Pixel centres (i + 0.5) inside the bounding box.
  const int first_column = std::max(0, static_cast<int>(std::ceil(low_x - 0.5)));
  const int last_column = std::min(raster.width - 1, static_cast<int>(std::floor(high_x - 0.5)));
  const int first_row = std::max(0, static_cast<int>(std::ceil(low_y - 0.5)));
  const int last_row = std::min(raster.height - 1, static_cast<int>(std::floor(high_y - 0.5)));
  for (int row = first_row; row <= last_row; ++row)
    for (int column = first_column; column <= last_column; ++column) {
      const Eigen::Vector2d centre(column + 0.5, row + 0.5);
      const double b0 = edge(s[1], s[2], centre) / area, b1 = edge(s[2], s[0], centre) / area,
                   b2 = edge(s[0], s[1], centre) / area;
      if (b0 < 0 || b1 < 0 || b2 < 0) continue;
      // Screen-space weights interpolate 1/z linearly; w_i / z_i, scaled by z, are the surface's weights.
      const double w0 = b0 / p[0].z(), w1 = b1 / p[1].z(), w2 = b2 / p[2].z();
      const double z = 1.0 / (w0 + w1 + w2);
      const int index = row * raster.width + column;
      if (raster.face[static_cast<size_t>(index)] >= 0 && z >= raster.depth[static_cast<size_t>(index)]) continue;
      raster.depth[static_cast<size_t>(index)] = static_cast<float>(z);
      raster.face[static_cast<size_t>(index)] = face;
      raster.barycentric[static_cast<size_t>(index)] =
          Eigen::Vector3f(static_cast<float>(w0 * z), static_cast<float>(w1 * z), static_cast<float>(w2 * z));
    }
}

}  // namespace

Raster rasterise(const Vertices& V_metres, const Faces& F, const Camera& camera) {
  Raster raster;
  raster.width = camera.width;
  raster.height = camera.height;
  const auto pixels = static_cast<size_t>(raster.pixels());
  raster.depth.assign(pixels, 0.0f);
  raster.face.assign(pixels, -1);
  raster.barycentric.assign(pixels, Eigen::Vector3f::Zero());
  Vertices camera_points(V_metres.rows(), 3);
  for (Eigen::Index i = 0; i < V_metres.rows(); ++i)
    camera_points.row(i) = camera.to_camera(V_metres.row(i).transpose()).transpose();
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d p[3] = {camera_points.row(F(f, 0)).transpose(), camera_points.row(F(f, 1)).transpose(),
                                  camera_points.row(F(f, 2)).transpose()};
    if (p[0].z() < kNearestCornerMetres || p[1].z() < kNearestCornerMetres || p[2].z() < kNearestCornerMetres) continue;
    draw_triangle(p, f, camera, raster);
  }
  return raster;
}

std::vector<Eigen::Vector3f> pixel_normals(const Raster& raster, const Vertices& V_metres, const Faces& F,
                                           const Camera& camera) {
  const Vertices normals = vertex_normals(V_metres, F);
  std::vector<Eigen::Vector3f> out(static_cast<size_t>(raster.pixels()), Eigen::Vector3f::Zero());
  for (int index = 0; index < raster.pixels(); ++index) {
    const int f = raster.face[static_cast<size_t>(index)];
    if (f < 0) continue;
    const Eigen::Vector3f& b = raster.barycentric[static_cast<size_t>(index)];
    const Eigen::Vector3d world = b.x() * normals.row(F(f, 0)).transpose() + b.y() * normals.row(F(f, 1)).transpose() +
                                  b.z() * normals.row(F(f, 2)).transpose();
    Eigen::Vector3d n = camera.rotation * world;
    if (n.norm() < 1e-12) continue;
    n.normalize();
    const Eigen::Vector3d towards_camera = -pixel_point(camera, index, raster.depth[static_cast<size_t>(index)]);
    if (n.dot(towards_camera) < 0) n = -n;
    out[static_cast<size_t>(index)] = n.cast<float>();
  }
  return out;
}

std::vector<float> view_cosines(const Raster& raster, const std::vector<Eigen::Vector3f>& normals,
                                const Camera& camera) {
  std::vector<float> out(static_cast<size_t>(raster.pixels()), 0.0f);
  for (int index = 0; index < raster.pixels(); ++index) {
    if (raster.face[static_cast<size_t>(index)] < 0) continue;
    const Eigen::Vector3d towards_camera =
        -pixel_point(camera, index, raster.depth[static_cast<size_t>(index)]).normalized();
    out[static_cast<size_t>(index)] =
        static_cast<float>(std::max(0.0, normals[static_cast<size_t>(index)].cast<double>().dot(towards_camera)));
  }
  return out;
}

}  // namespace demea::render
