#pragma once

// Error statistics shared by every metric of the workbench: a list of signed
// errors summarised as count, bias (signed mean), median |e|, RMSE, p95 |e|,
// max |e| and mean relative error. Percentiles interpolate linearly between
// order statistics (the "type 7" definition of R and NumPy's default), so a
// hand-worked example can check them. docs/metrics.md.

#include <limits>
#include <string>
#include <vector>

#include "core/json_fields.h"

namespace rovio {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ErrorStats {
  int n = 0;                      // finite errors summarised
  double bias = kNaN;             // mean signed error
  double median_abs = kNaN;       // median |e|
  double rmse = kNaN;             // sqrt(mean e^2)
  double p95_abs = kNaN;          // 95th percentile of |e|
  double max_abs = kNaN;          // max |e|
  double mean_relative = kNaN;    // mean |e| / truth (NaN without truths)
};

// q in [0, 1] of `values` (copied and sorted), linear between order
// statistics: position q (n - 1). NaN for an empty list; non-finite values are
// skipped.
// (The median is core/segments.h MedianOfFinite: the same value, in O(n).)
double Percentile(std::vector<double> values, double q);

// `errors[i]` signed; `truths[i]` (may be empty) the true value, for the
// relative error |e| / |truth|. Non-finite errors are skipped (not counted).
ErrorStats ComputeErrorStats(const std::vector<double>& errors, const std::vector<double>& truths = {});

// {"n", "bias<suffix>", "median_abs<suffix>", "rmse<suffix>", "p95_abs<suffix>",
// "max_abs<suffix>", "mean_relative"}; undefined values are null. `suffix` is
// the unit, e.g. "_m" or "_deg".
Json ErrorStatsToJson(const ErrorStats& stats, const std::string& suffix);

}  // namespace rovio
