#pragma once
// The latent map: a dataset's latents (demea::Latent, as Model::encode returns them) projected to
// 2D by PCA, with its inverse, picking and nearest neighbours, so that Studio's map, its sliders
// and its cursor agree. All functions throw demea::Error for bad input (empty sets, ragged or
// non-finite latents, sizes that differ from the map's).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <vector>

#include "demea/core/latent_ops.hpp"

namespace demea {

struct LatentNeighbour {
  int index = -1;       // into the map's samples
  double distance = 0;  // Euclidean, in latent space
};

class LatentMap {
 public:
  // Fits the PCA (mean, two leading principal axes) to `latents`: at least one latent of at least
  // two dimensions, all of one size, all finite. Builds a uniform grid over the 2D points for
  // picking. Axis signs are fixed (the largest component of each axis is positive), so the same
  // latents always give the same picture.
  explicit LatentMap(const std::vector<Latent>& latents);

  int size() const { return static_cast<int>(latents_.rows()); }
  int dimensions() const { return static_cast<int>(latents_.cols()); }
  Latent latent(int index) const;
  // Sample `index`'s 2D position (PC1, PC2).
  Eigen::Vector2d point(int index) const { return points_.row(index).transpose(); }
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& points() const { return points_; }
  const Eigen::AlignedBox2d& bounds() const { return bounds_; }
  // Fraction of the latents' total variance along PC1 and PC2 (0 when they do not vary).
  const Eigen::Vector2d& explained_variance() const { return explained_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& axes() const { return axes_; }  // D x 2, orthonormal

  Eigen::Vector2d project(const Latent& z) const;
  // The inverse of project on the map: the nearest sample's latent moved in the PCA plane,
  // z_k + A (p - p_k), i.e. mean + A p plus the nearest sample's residual off the plane.
  // project(unproject(p)) == p, and unproject(point(k)) is sample k's latent exactly.
  Latent unproject(const Eigen::Vector2d& p) const;
  // The sample whose 2D point is nearest to p and no farther than max_distance; -1 when none.
  int nearest_point(const Eigen::Vector2d& p,
                    double max_distance = std::numeric_limits<double>::infinity()) const;
  // The k samples nearest to z in latent space, nearest first (fewer when the map is smaller).
  std::vector<LatentNeighbour> nearest_latents(const Latent& z, int k) const;

 private:
  void require_size(const Latent& z, const char* what) const;
  void build_grid();

  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> latents_;  // N x D
  Eigen::VectorXd mean_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> axes_, points_;
  Eigen::Vector2d explained_ = Eigen::Vector2d::Zero();
  Eigen::AlignedBox2d bounds_;
  // Uniform grid over bounds_: cell (x, y) holds cell_points_[cell_start_[c] .. cell_start_[c + 1]).
  int grid_x_ = 1, grid_y_ = 1;
  double cell_ = 1;
  std::vector<int> cell_start_, cell_points_;
};

// `count` points evenly spaced by arc length along the polyline `path`, first and last included
// (count >= 2; a path of one point, or of zero length, repeats it). Throws for an empty path.
std::vector<Eigen::Vector2d> resample_path(const std::vector<Eigen::Vector2d>& path, int count);

}  // namespace demea
