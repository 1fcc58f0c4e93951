#pragma once
// Dividing a whole number of things among parts in proportion to weights.
#include <vector>

namespace demea {

// Largest-remainder apportionment of `total` in proportion to `weights` (equal shares when every
// weight is 0), with each part's count kept within [at_least[p], at_most[p]]. The counts sum to
// `total` unless the bounds forbid it: then they sum to the nearest reachable value (sum of
// at_least when that exceeds total, sum of at_most when total exceeds that). Ties go to the lower
// part index. Requires at_least[p] <= at_most[p].
std::vector<int> apportion(int total, const std::vector<double>& weights, const std::vector<int>& at_least,
                           const std::vector<int>& at_most);

}  // namespace demea
