#pragma once
// The statistics of results, in one place: the Wilson score interval of a capture rate (summary.json,
// the sweep's pooled evaluation) and Student's t interval of a mean across seeds (aggregate.csv,
// curves.csv), and the median of repeated measurements (pursuit bench). Pure: no files, no clock.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace pursuit::tools {

/// A mean with a two-sided interval; lo/hi are NaN when it cannot be formed (fewer than 2 values).
struct Interval {
  double mean = 0.0;
  double lo = 0.0;
  double hi = 0.0;
  std::size_t n = 0;
};

/// Wilson score 95% interval for k successes in n trials (n = 0 gives [0, 1]).
std::pair<double, double> wilson_interval(uint64_t k, uint64_t n);
/// P(T <= t) for Student's t distribution with `df` degrees of freedom (df > 0).
double student_t_cdf(double t, double df);
/// The p-quantile of Student's t distribution with `df` degrees of freedom (df > 0, 0 < p < 1).
double student_t_quantile(double p, double df);
/// The median of `xs` (the mean of the middle two for an even count); 0 when empty.
double median(std::vector<double> xs);
/// Mean of `xs` with its `confidence` Student t interval (clipped to [0, 1] if `clip_unit`).
Interval t_interval(const std::vector<double>& xs, double confidence = 0.95, bool clip_unit = true);

}  // namespace pursuit::tools
