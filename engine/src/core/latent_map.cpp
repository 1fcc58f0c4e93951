#include "demea/core/latent_map.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "demea/core/error.hpp"

namespace demea {

namespace {

constexpr double kPointsPerCell = 2;

int cell_of(double value, double origin, double cell, int cells) {
  const double c = std::floor((value - origin) / cell);
  return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(cells - 1)));
}

}  // namespace

LatentMap::LatentMap(const std::vector<Latent>& latents) {
  if (latents.empty()) throw Error("latent map: no latents to project");
  const size_t d = latents.front().size();
  if (d < 2) throw Error("latent map: latents need at least 2 dimensions, these have " + std::to_string(d));
  const auto n = static_cast<Eigen::Index>(latents.size());
  latents_.resize(n, static_cast<Eigen::Index>(d));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Latent& z = latents[static_cast<size_t>(i)];
    if (z.size() != d)
      throw Error("latent map: latent " + std::to_string(i) + " has " + std::to_string(z.size()) +
                  " dimensions, latent 0 has " + std::to_string(d));
    for (size_t k = 0; k < d; ++k) {
      if (!std::isfinite(z[k])) throw Error("latent map: latent " + std::to_string(i) + " holds a non-finite value");
      latents_(i, static_cast<Eigen::Index>(k)) = z[k];
    }
  }
  const Eigen::MatrixXd centred = latents_.cast<double>().rowwise() - latents_.cast<double>().colwise().mean();
  mean_ = latents_.cast<double>().colwise().mean().transpose();
  const Eigen::MatrixXd covariance = centred.transpose() * centred / static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const Eigen::Index dims = covariance.rows();
  axes_.resize(dims, 2);
  for (int a = 0; a < 2; ++a) {
    Eigen::VectorXd axis = eigen.eigenvectors().col(dims - 1 - a);  // eigenvalues ascend
    Eigen::Index largest = 0;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis(largest) < 0) axis = -axis;
    axes_.col(a) = axis;
  }
  const double total = covariance.trace();
  if (total > 0)
    for (int a = 0; a < 2; ++a) explained_(a) = std::max(0.0, eigen.eigenvalues()(dims - 1 - a)) / total;
  points_ = centred * axes_;
  bounds_ = Eigen::AlignedBox2d(points_.colwise().minCoeff().transpose(), points_.colwise().maxCoeff().transpose());
  build_grid();
}

void LatentMap::build_grid() {
  const Eigen::Vector2d extent = bounds_.sizes();
  const double area = std::max(extent.x(), 1e-12) * std::max(extent.y(), 1e-12);
  cell_ = std::sqrt(area * kPointsPerCell / size());
  cell_ = std::max({cell_, extent.maxCoeff() / 4096, 1e-12});
  grid_x_ = std::max(1, static_cast<int>(std::ceil(extent.x() / cell_)));
  grid_y_ = std::max(1, static_cast<int>(std::ceil(extent.y() / cell_)));
  std::vector<int> cell_index(static_cast<size_t>(size()));
  cell_start_.assign(static_cast<size_t>(grid_x_) * static_cast<size_t>(grid_y_) + 1, 0);
  for (int i = 0; i < size(); ++i) {
    const int cx = cell_of(points_(i, 0), bounds_.min().x(), cell_, grid_x_);
    const int cy = cell_of(points_(i, 1), bounds_.min().y(), cell_, grid_y_);
    cell_index[static_cast<size_t>(i)] = cy * grid_x_ + cx;
    ++cell_start_[static_cast<size_t>(cell_index[static_cast<size_t>(i)]) + 1];
  }
  for (size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_points_.resize(static_cast<size_t>(size()));
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < size(); ++i) cell_points_[static_cast<size_t>(fill[static_cast<size_t>(cell_index[static_cast<size_t>(i)])]++)] = i;
}

Latent LatentMap::latent(int index) const {
  if (index < 0 || index >= size())
    throw Error("latent map: sample " + std::to_string(index) + " is not one of the " + std::to_string(size()));
  const auto row = latents_.row(index);
  return Latent(row.data(), row.data() + row.size());
}

void LatentMap::require_size(const Latent& z, const char* what) const {
  if (static_cast<int>(z.size()) != dimensions())
    throw Error(std::string("latent map: ") + what + ": the latent has " + std::to_string(z.size()) +
                " dimensions, the map's have " + std::to_string(dimensions()));
}

Eigen::Vector2d LatentMap::project(const Latent& z) const {
  require_size(z, "project");
  const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXf>(z.data(), dimensions()).cast<double>() - mean_;
  return axes_.transpose() * v;
}

Latent LatentMap::unproject(const Eigen::Vector2d& p) const {
  if (!p.allFinite()) throw Error("latent map: the map position is not finite");
  const int k = nearest_point(p);
  const Eigen::VectorXd offset = axes_ * (p - point(k));
  Latent z = latent(k);
  for (int i = 0; i < dimensions(); ++i) z[static_cast<size_t>(i)] = static_cast<float>(z[static_cast<size_t>(i)] + offset(i));
  return z;
}

int LatentMap::nearest_point(const Eigen::Vector2d& p, double max_distance) const {
  if (!p.allFinite()) return -1;
  const Eigen::Vector2d origin = bounds_.min();
  const int cx = cell_of(p.x(), origin.x(), cell_, grid_x_), cy = cell_of(p.y(), origin.y(), cell_, grid_y_);
  int best = -1;
  double best_squared = max_distance * max_distance;
  for (int ring = 0;; ++ring) {
    const int x0 = cx - ring, x1 = cx + ring, y0 = cy - ring, y1 = cy + ring;
    for (int y = std::max(0, y0); y <= std::min(grid_y_ - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(grid_x_ - 1, x1); ++x) {
        if (x != x0 && x != x1 && y != y0 && y != y1) continue;  // inner cells: earlier rings
        const auto c = static_cast<size_t>(y * grid_x_ + x);
        for (int s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
          const int i = cell_points_[static_cast<size_t>(s)];
          const double squared = (points_.row(i).transpose() - p).squaredNorm();
          if (squared <= best_squared && (best < 0 || squared < best_squared || i < best)) best = i, best_squared = squared;
        }
      }
    // Anything not yet searched lies beyond a side of the block that has not reached the grid's edge.
    double bound = std::numeric_limits<double>::infinity();
    if (x0 > 0) bound = std::min(bound, std::max(0.0, p.x() - (origin.x() + x0 * cell_)));
    if (x1 < grid_x_ - 1) bound = std::min(bound, std::max(0.0, origin.x() + (x1 + 1) * cell_ - p.x()));
    if (y0 > 0) bound = std::min(bound, std::max(0.0, p.y() - (origin.y() + y0 * cell_)));
    if (y1 < grid_y_ - 1) bound = std::min(bound, std::max(0.0, origin.y() + (y1 + 1) * cell_ - p.y()));
    if (std::isinf(bound) || bound * bound > best_squared) return best;
  }
}

std::vector<LatentNeighbour> LatentMap::nearest_latents(const Latent& z, int k) const {
  require_size(z, "nearest neighbours");
  const Eigen::VectorXf query = Eigen::Map<const Eigen::VectorXf>(z.data(), dimensions());
  std::vector<LatentNeighbour> all(static_cast<size_t>(size()));
  for (int i = 0; i < size(); ++i)
    all[static_cast<size_t>(i)] = {i, (latents_.row(i).transpose() - query).cast<double>().norm()};
  const auto keep = static_cast<std::ptrdiff_t>(std::clamp(k, 0, size()));
  std::partial_sort(all.begin(), all.begin() + keep, all.end(), [](const LatentNeighbour& a, const LatentNeighbour& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
  });
  all.resize(static_cast<size_t>(keep));
  return all;
}

std::vector<Eigen::Vector2d> resample_path(const std::vector<Eigen::Vector2d>& path, int count) {
  if (path.empty()) throw Error("latent path: the path has no points");
  if (count < 2) throw Error("latent path: an animation needs at least 2 frames, not " + std::to_string(count));
  std::vector<double> along(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) along[i] = along[i - 1] + (path[i] - path[i - 1]).norm();
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<size_t>(count));
  size_t segment = 1;
  for (int f = 0; f < count; ++f) {
    const double at = along.back() * f / (count - 1);
    while (segment + 1 < path.size() && along[segment] < at) ++segment;
    if (path.size() == 1 || along[segment] <= along[segment - 1]) {
      out.push_back(path[std::min(segment, path.size() - 1)]);
      continue;
    }
    const double t = std::clamp((at - along[segment - 1]) / (along[segment] - along[segment - 1]), 0.0, 1.0);
    out.push_back(path[segment - 1] + t * (path[segment] - path[segment - 1]));
  }
  out.back() = path.back();
  return out;
}

}  // namespace demea
