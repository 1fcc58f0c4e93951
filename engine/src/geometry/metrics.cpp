#include "demea/geometry/metrics.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>

#include "demea/core/error.hpp"

namespace demea {
namespace {

void require_same_shape(const Vertices& a, const Vertices& b, const char* what) {
  if (a.rows() != b.rows())
    throw Error(std::string(what) + ": vertex counts differ (" + std::to_string(a.rows()) + " vs " +
                std::to_string(b.rows()) + ")");
}

}  // namespace

ErrorStats summarize(std::vector<double> values) {
  ErrorStats stats;
  stats.count = static_cast<long long>(values.size());
  if (values.empty()) return stats;
  const double n = static_cast<double>(values.size());
  double sum = 0, sum_squares = 0;
  for (double v : values) {
    sum += v;
    sum_squares += v * v;
  }
  stats.mean = sum / n;
  double squared_deviation = 0;  // two-pass: no cancellation for large means
  for (double v : values) squared_deviation += (v - stats.mean) * (v - stats.mean);
  stats.std = std::sqrt(squared_deviation / n);
  stats.rms = std::sqrt(sum_squares / n);
  stats.max = *std::max_element(values.begin(), values.end());
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle), values.end());
  stats.median = values[middle];
  if (values.size() % 2 == 0) {
    const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(middle));
    stats.median = 0.5 * (lower + stats.median);
  }
  return stats;
}

Eigen::VectorXd per_vertex_error(const Vertices& a, const Vertices& b) {
  require_same_shape(a, b, "per-vertex error");
  return (a - b).rowwise().norm();
}

Eigen::VectorXd edge_length_distortion(const Vertices& predicted, const Vertices& reference, const Faces& F) {
  return edge_length_distortion(predicted, reference, unique_edges(F));
}

Eigen::VectorXd edge_length_distortion(const Vertices& predicted, const Vertices& reference,
                                       const Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>& edges) {
  require_same_shape(predicted, reference, "edge length distortion");
  Eigen::VectorXd distortion(edges.rows());
  for (Eigen::Index e = 0; e < edges.rows(); ++e) {
    const int i = edges(e, 0), j = edges(e, 1);
    if (i < 0 || j < 0 || i >= reference.rows() || j >= reference.rows())
      throw Error("edge length distortion: face index out of range");
    const double reference_length = (reference.row(i) - reference.row(j)).norm();
    const double predicted_length = (predicted.row(i) - predicted.row(j)).norm();
    if (reference_length == 0)
      throw Error("edge length distortion: reference edge " + std::to_string(i) + "-" + std::to_string(j) +
                  " has zero length");
    distortion[e] = std::abs(predicted_length - reference_length) / reference_length;
  }
  return distortion;
}

Eigen::VectorXd face_normal_deviation(const Vertices& predicted, const Vertices& reference, const Faces& F) {
  require_same_shape(predicted, reference, "face normal deviation");
  Eigen::VectorXd angle(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int c = 0; c < 3; ++c)
      if (F(f, c) < 0 || F(f, c) >= reference.rows()) throw Error("face normal deviation: face index out of range");
    const auto normal = [&](const Vertices& V) -> Eigen::Vector3d {
      const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      return (b - a).cross(c - a);
    };
    const Eigen::Vector3d p = normal(predicted), r = normal(reference);
    const double norms = p.norm() * r.norm();
    // atan2 of |p x r| and p . r: accurate for small angles too, unlike acos.
    angle[f] = norms > 0 ? std::atan2(p.cross(r).norm(), p.dot(r)) * 180.0 / M_PI : std::nan("");
  }
  return angle;
}

double quantile(std::vector<double> values, double q) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }), values.end());
  if (values.empty()) return 0;
  const double position = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<size_t>(std::floor(position));
  // Two order statistics by selection, not a sort: the pooled test figures select among 18M values.
  const auto at_below = values.begin() + static_cast<std::ptrdiff_t>(below);
  std::nth_element(values.begin(), at_below, values.end());
  const double lower = *at_below;
  const double upper = below + 1 < values.size() ? *std::min_element(at_below + 1, values.end()) : lower;
  return lower + (position - static_cast<double>(below)) * (upper - lower);
}

Eigen::VectorXd vertex_edge_distortion(const Vertices& predicted, const Vertices& reference, const Faces& F) {
  const auto edges = unique_edges(F);
  const Eigen::VectorXd per_edge = edge_length_distortion(predicted, reference, edges);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(reference.rows());
  for (Eigen::Index e = 0; e < edges.rows(); ++e)
    for (int end = 0; end < 2; ++end) out[edges(e, end)] = std::max(out[edges(e, end)], per_edge[e]);
  return out;
}

Eigen::VectorXd vertex_normal_deviation(const Vertices& predicted, const Vertices& reference, const Faces& F) {
  const Eigen::VectorXd per_face = face_normal_deviation(predicted, reference, F);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(reference.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (!std::isnan(per_face[f]))
      for (int c = 0; c < 3; ++c) out[F(f, c)] = std::max(out[F(f, c)], per_face[f]);
  return out;
}

namespace {
ArtifactStats artifact_stats_of(const std::vector<double>& edges, const std::vector<double>& normals) {
  ArtifactStats s;
  s.edge_change_p99 = quantile(edges, 0.99);
  s.edge_change_max = edges.empty() ? 0 : *std::max_element(edges.begin(), edges.end());
  s.normal_deviation_p95_deg = quantile(normals, 0.95);
  return s;
}
}  // namespace

ArtifactStats artifact_stats(const Eigen::VectorXd& edge_distortion, const Eigen::VectorXd& normal_deviation) {
  return artifact_stats_of({edge_distortion.data(), edge_distortion.data() + edge_distortion.size()},
                           {normal_deviation.data(), normal_deviation.data() + normal_deviation.size()});
}

Faces faces_within(const Faces& F, const std::vector<int>& region) {
  const int largest = region.empty() ? -1 : *std::max_element(region.begin(), region.end());
  std::vector<bool> inside(static_cast<size_t>(largest + 1), false);
  for (int v : region) {
    if (v < 0) throw Error("faces_within: negative vertex index " + std::to_string(v));
    inside[static_cast<size_t>(v)] = true;
  }
  const auto in_region = [&](int v) { return v >= 0 && v <= largest && inside[static_cast<size_t>(v)]; };
  std::vector<Eigen::Index> kept;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    if (in_region(F(f, 0)) && in_region(F(f, 1)) && in_region(F(f, 2))) kept.push_back(f);
  Faces out(static_cast<Eigen::Index>(kept.size()), 3);
  for (size_t k = 0; k < kept.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = F.row(kept[k]);
  return out;
}

ArtifactPool::ArtifactPool(Faces F) : F_(std::move(F)), mesh_edges_(unique_edges(F_)) {}

ArtifactStats ArtifactPool::add(const Vertices& predicted, const Vertices& reference) {
  const Eigen::VectorXd d = edge_length_distortion(predicted, reference, mesh_edges_);
  const Eigen::VectorXd n = face_normal_deviation(predicted, reference, F_);
  edges_.insert(edges_.end(), d.data(), d.data() + d.size());
  normals_.insert(normals_.end(), n.data(), n.data() + n.size());
  return artifact_stats(d, n);
}

ArtifactStats ArtifactPool::pooled() const { return artifact_stats_of(edges_, normals_); }

double ArtifactPool::mean_edge_distortion() const {
  double sum = 0;
  for (double d : edges_) sum += d;
  return edges_.empty() ? 0.0 : sum / static_cast<double>(edges_.size());
}

}  // namespace demea
