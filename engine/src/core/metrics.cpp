#include "demea/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "demea/error.hpp"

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
  require_same_shape(predicted, reference, "edge length distortion");
  const auto edges = unique_edges(F);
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

}  // namespace demea
