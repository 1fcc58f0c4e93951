#include "demea/geometry/apportion.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace demea {

std::vector<int> apportion(int total, const std::vector<double>& weights, const std::vector<int>& at_least,
                           const std::vector<int>& at_most) {
  const size_t parts = weights.size();
  const double weight_sum = std::accumulate(weights.begin(), weights.end(), 0.0);
  std::vector<double> share(parts);
  std::vector<int> count(parts);
  int sum = 0;
  for (size_t p = 0; p < parts; ++p) {
    share[p] = weight_sum > 0.0 ? total * weights[p] / weight_sum : double(total) / double(parts);
    count[p] = std::clamp(static_cast<int>(std::floor(share[p])), at_least[p], at_most[p]);
    sum += count[p];
  }
  // One at a time to the part furthest below its share, or from the part furthest above it.
  while (sum != total) {
    const bool add = sum < total;
    int best = -1;
    double best_gap = 0.0;
    for (size_t p = 0; p < parts; ++p) {
      if (add ? count[p] >= at_most[p] : count[p] <= at_least[p]) continue;
      const double gap = add ? share[p] - count[p] : count[p] - share[p];
      if (best < 0 || gap > best_gap) {
        best = static_cast<int>(p);
        best_gap = gap;
      }
    }
    if (best < 0) break;
    count[static_cast<size_t>(best)] += add ? 1 : -1;
    sum += add ? 1 : -1;
  }
  return count;
}

}  // namespace demea
