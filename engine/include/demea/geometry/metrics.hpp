#pragma once
// Error measures in the data's own units.
#include <vector>

#include "demea/geometry/mesh.hpp"

namespace demea {

struct ErrorStats {
  double mean = 0, std = 0, median = 0, max = 0, rms = 0;
  long long count = 0;
};

// Statistics over a list of values (std is the population standard deviation).
ErrorStats summarize(std::vector<double> values);

// |a_i - b_i| per vertex. Throws demea::Error if the shapes differ.
Eigen::VectorXd per_vertex_error(const Vertices& a, const Vertices& b);

// Relative edge-length distortion per edge of F: | |e_pred| - |e_ref| | / |e_ref|.
Eigen::VectorXd edge_length_distortion(const Vertices& predicted, const Vertices& reference,
                                       const Faces& F);
// The same over given edges (unique_edges(F), in its order), for many meshes of one template.
Eigen::VectorXd edge_length_distortion(const Vertices& predicted, const Vertices& reference,
                                       const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& edges);

// Angle in degrees between each face's normal on `predicted` and on `reference`; NaN for a face
// that is degenerate (zero area) on either mesh.
Eigen::VectorXd face_normal_deviation(const Vertices& predicted, const Vertices& reference, const Faces& F);

// The q-quantile (q in [0, 1]) by linear interpolation between order statistics, ignoring NaNs;
// 0 for no values.
double quantile(std::vector<double> values, double q);

// Per vertex, the largest of edge_length_distortion over its edges and the largest
// face_normal_deviation over its faces (0 for an isolated vertex): local artifacts as heatmaps.
Eigen::VectorXd vertex_edge_distortion(const Vertices& predicted, const Vertices& reference, const Faces& F);
Eigen::VectorXd vertex_normal_deviation(const Vertices& predicted, const Vertices& reference, const Faces& F);

// Local artifacts (spikes, crumpled parts) that a mean error cannot see: the 99th percentile and
// the maximum of the per-edge relative length change, and the 95th percentile of the face-normal
// angle in degrees.
struct ArtifactStats {
  double edge_change_p99 = 0, edge_change_max = 0, normal_deviation_p95_deg = 0;
};
ArtifactStats artifact_stats(const Eigen::VectorXd& edge_distortion, const Eigen::VectorXd& normal_deviation);

// The faces of F whose three vertices all lie in `region` (vertex indices, any order): the
// triangles over which a region's edges and normals are measured.
Faces faces_within(const Faces& F, const std::vector<int>& region);

// Artifact figures pooled over many reconstructions of one mesh: percentiles over every edge and
// face of every sample added, so one bad sample among many still shows in the maximum.
class ArtifactPool {
 public:
  explicit ArtifactPool(Faces F);
  // Adds one reconstruction and returns its own figures.
  ArtifactStats add(const Vertices& predicted, const Vertices& reference);
  ArtifactStats pooled() const;
  double mean_edge_distortion() const;  // over every edge of every sample; 0 before add()
  Eigen::Index faces() const { return F_.rows(); }

 private:
  Faces F_;
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> mesh_edges_;  // unique_edges(F_), found once
  std::vector<double> edges_, normals_;
};

}  // namespace demea
