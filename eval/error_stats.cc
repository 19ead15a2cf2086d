#include "eval/error_stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/segments.h"

namespace rovio {

// Type 7: the order statistics x_0 <= ... <= x_{n-1} sit at positions 0..n-1
// and the q-quantile is read at position q (n - 1), linearly between the two
// neighbours.
double Percentile(std::vector<double> values, double q) {
  if (!(q >= 0.0 && q <= 1.0)) throw std::invalid_argument("Percentile: q must lie in [0, 1]");
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
               values.end());
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(position));
  const size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (position - lo) * (values[hi] - values[lo]);
}

// mean_relative = mean(|e| / |truth|) over the finite errors whose truth is
// finite and nonzero.
ErrorStats ComputeErrorStats(const std::vector<double>& errors, const std::vector<double>& truths) {
  if (!truths.empty() && truths.size() != errors.size()) {
    throw std::invalid_argument("ComputeErrorStats: one truth per error");
  }
  ErrorStats stats;
  std::vector<double> abs_errors;
  double sum = 0.0, sum_sq = 0.0, relative_sum = 0.0;
  int relative_n = 0;
  for (size_t i = 0; i < errors.size(); ++i) {
    const double e = errors[i];
    if (!std::isfinite(e)) continue;
    abs_errors.push_back(std::abs(e));
    sum += e;
    sum_sq += e * e;
    if (!truths.empty() && std::isfinite(truths[i]) && truths[i] != 0.0) {
      relative_sum += std::abs(e) / std::abs(truths[i]);
      ++relative_n;
    }
  }
  stats.n = static_cast<int>(abs_errors.size());
  if (stats.n == 0) return stats;
  stats.bias = sum / stats.n;
  stats.rmse = std::sqrt(sum_sq / stats.n);
  stats.max_abs = *std::max_element(abs_errors.begin(), abs_errors.end());
  stats.median_abs = MedianOfFinite(abs_errors);
  stats.p95_abs = Percentile(std::move(abs_errors), 0.95);
  if (relative_n > 0) stats.mean_relative = relative_sum / relative_n;
  return stats;
}

Json ErrorStatsToJson(const ErrorStats& stats, const std::string& suffix) {
  return {{"n", stats.n},
          {"bias" + suffix, NumberOrNull(stats.bias)},
          {"median_abs" + suffix, NumberOrNull(stats.median_abs)},
          {"rmse" + suffix, NumberOrNull(stats.rmse)},
          {"p95_abs" + suffix, NumberOrNull(stats.p95_abs)},
          {"max_abs" + suffix, NumberOrNull(stats.max_abs)},
          {"mean_relative", NumberOrNull(stats.mean_relative)}};
}

}  // namespace rovio
