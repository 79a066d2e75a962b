// Order statistics of samples: one definition for every table and counter.
#ifndef SWARMFUSE_EVAL_STATISTICS_H_
#define SWARMFUSE_EVAL_STATISTICS_H_

#include <vector>

namespace swarmfuse::eval {

// The q-quantile (q in [0, 1]) by linear interpolation between the order
// statistics (numpy's default): q = 0.5 is the median, q = 0.95 the p95.
// NaN when `v` is empty.
double Quantile(std::vector<double> v, double q);
double Median(std::vector<double> v);

}  // namespace swarmfuse::eval

#endif  // SWARMFUSE_EVAL_STATISTICS_H_
