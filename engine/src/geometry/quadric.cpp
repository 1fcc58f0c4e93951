#include "geometry/quadric.hpp"

#include <Eigen/Geometry>
#include <array>

#include "geometry/collapse_mesh.hpp"

namespace demea::detail {

std::vector<Quadric> vertex_quadrics(const Vertices& V, const CollapseMesh& topology,
                                     PlaneWeight weight) {
  const auto point = [&V](int i) -> Eigen::Vector3d { return V.row(i).transpose(); };
  std::vector<Quadric> quadrics(static_cast<size_t>(topology.num_vertices()));
  for (int v = 0; v < topology.num_vertices(); ++v) {
    Quadric& q = quadrics[static_cast<size_t>(v)];
    for (int f : topology.faces_of(v)) {
      const std::array<int, 3>& tri = topology.face(f);
      const Eigen::Vector3d a = point(tri[0]);
      const Eigen::Vector3d normal = (point(tri[1]) - a).cross(point(tri[2]) - a);
      if (normal.squaredNorm() == 0.0) continue;
      const Eigen::Vector3d unit_normal = normal.normalized();
      q += Quadric::plane(unit_normal, a, weight == PlaneWeight::area ? 0.5 * normal.norm() : 1.0);
      for (int k = 0; k < 3; ++k) {
        const int from = tri[static_cast<size_t>(k)], to = tri[static_cast<size_t>((k + 1) % 3)];
        if ((from != v && to != v) || topology.faces_on_edge(from, to) != 1) continue;
        const Eigen::Vector3d side = point(to) - point(from);
        const Eigen::Vector3d side_normal = side.cross(unit_normal);
        if (side_normal.squaredNorm() == 0.0) continue;
        q += Quadric::plane(side_normal.normalized(), point(from),
                            weight == PlaneWeight::area ? side.squaredNorm() : 1.0);
      }
    }
  }
  return quadrics;
}

}  // namespace demea::detail
