#include "eval/statistics.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace swarmfuse::eval {

double Quantile(std::vector<double> v, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw std::invalid_argument("Quantile: q must be in [0, 1]");
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v.back();
}

double Median(std::vector<double> v) { return Quantile(std::move(v), 0.5); }

}  // namespace swarmfuse::eval
