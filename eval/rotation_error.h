#pragma once

// Turn errors: per step the measured turn against the true one (pose_truth),
// summarised per estimator, and the drift accumulated over each full 360
// degrees (the second paper: about 2 degrees after two full turns of 18 steps).
// docs/metrics.md.

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "eval/error_stats.h"

namespace rovio {

struct TurnStep {
  int station = 0;
  int step = 0;
  double measured_deg = kNaN;  // the turn the estimator reported (or the command it fell back to)
  double true_deg = kNaN;      // from pose_truth
  std::string source;          // "vision down", "vision up", "commanded", ...
  bool fallback = false;       // the estimator failed and the command was used
  double Error() const { return measured_deg - true_deg; }
};

struct RotationStats {
  std::string method;
  int steps = 0;             // steps with a true turn
  int failures = 0;          // steps the estimator could not measure
  int fallbacks = 0;         // steps whose turn came from the command instead
  ErrorStats step_error;     // signed per-step errors (deg); failures excluded unless they fell back
  // Per station, after each full 360 degrees of true turning: the accumulated
  // measured minus true turn (deg), in order. A station that turned less than
  // 360 degrees adds none.
  std::vector<double> drift_deg;
  std::vector<double> loop_residual_deg;  // per station, as the mapper reported it
};

// `steps` in station/step order. Drift accumulates each station's errors
// separately, and is read when the station's accumulated true turn first
// reaches k x 360 degrees (within 1 degree) for k = 1, 2, ...
RotationStats ComputeRotationStats(const std::string& method, const std::vector<TurnStep>& steps,
                                   const std::vector<double>& loop_residual_deg = {});

// rotation.estimators[] entry: {method, steps, failures, fallbacks,
// rms_step_error_deg, median_abs_step_error_deg, p95_abs_step_error_deg,
// max_step_error_deg, bias_step_error_deg, drift_deg [..], loop_residual_deg [..]}.
Json RotationStatsToJson(const RotationStats& stats);

}  // namespace rovio
