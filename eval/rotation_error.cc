#include "eval/rotation_error.h"

#include <cmath>
#include <map>

namespace rovio {
namespace {

// One station's running sums for the drift readings.
struct StationDrift {
  double true_deg = 0.0;
  double error_deg = 0.0;  // NaN once a step failed: the accumulated measured turn is unknown
  int revolutions = 0;
  std::vector<double> drift_deg;
};

// A full turn is read within 1 degree of k x 360, so a sequence of 18 true
// steps that sums to 359.6 degrees still counts as one revolution.
constexpr double kRevolutionToleranceDeg = 1.0;

Json NumbersOrNull(const std::vector<double>& values) {
  Json array = Json::array();
  for (double v : values) array.push_back(NumberOrNull(v));
  return array;
}

}  // namespace

// A step counts when its true turn is finite. A non-finite measured turn is a
// failure: no error, and its station's later drift readings are NaN (the
// accumulated measured turn is unknown). A fallback's turn is the command it
// used, so its error is included and it is not a failure.
RotationStats ComputeRotationStats(const std::string& method, const std::vector<TurnStep>& steps,
                                   const std::vector<double>& loop_residual_deg) {
  RotationStats stats;
  stats.method = method;
  stats.loop_residual_deg = loop_residual_deg;
  std::vector<int> station_order;
  std::map<int, StationDrift> stations;
  std::vector<double> errors;
  for (const TurnStep& step : steps) {
    if (!std::isfinite(step.true_deg)) continue;
    ++stats.steps;
    stats.fallbacks += step.fallback;
    if (!stations.count(step.station)) station_order.push_back(step.station);
    StationDrift& drift = stations[step.station];
    const bool measured = std::isfinite(step.measured_deg);
    if (measured) {
      errors.push_back(step.Error());
      drift.error_deg += step.Error();
    } else {
      ++stats.failures;
      drift.error_deg = kNaN;
    }
    drift.true_deg += step.true_deg;
    while (std::abs(drift.true_deg) >= 360.0 * (drift.revolutions + 1) - kRevolutionToleranceDeg) {
      ++drift.revolutions;
      drift.drift_deg.push_back(drift.error_deg);
    }
  }
  stats.step_error = ComputeErrorStats(errors);
  for (int station : station_order) {
    const std::vector<double>& d = stations[station].drift_deg;
    stats.drift_deg.insert(stats.drift_deg.end(), d.begin(), d.end());
  }
  return stats;
}

Json RotationStatsToJson(const RotationStats& stats) {
  return {{"method", stats.method},
          {"steps", stats.steps},
          {"failures", stats.failures},
          {"fallbacks", stats.fallbacks},
          {"rms_step_error_deg", NumberOrNull(stats.step_error.rmse)},
          {"median_abs_step_error_deg", NumberOrNull(stats.step_error.median_abs)},
          {"p95_abs_step_error_deg", NumberOrNull(stats.step_error.p95_abs)},
          {"max_step_error_deg", NumberOrNull(stats.step_error.max_abs)},
          {"bias_step_error_deg", NumberOrNull(stats.step_error.bias)},
          {"drift_deg", NumbersOrNull(stats.drift_deg)},
          {"loop_residual_deg", NumbersOrNull(stats.loop_residual_deg)}};
}

}  // namespace rovio
