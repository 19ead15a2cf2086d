#include "core/scan_poses.h"

#include <algorithm>
#include <cmath>

#include "core/camera_model.h"
#include "core/error.h"

namespace rovio {

std::vector<double> ChainHeadings(const std::vector<StepRotation>& steps) {
  std::vector<double> heading(steps.size(), 0.0);
  for (size_t k = 1; k < steps.size(); ++k) heading[k] = heading[k - 1] + steps[k - 1].yaw_rad;
  return heading;
}

LoopCorrectedHeadings CorrectLoop(const std::vector<StepRotation>& steps) {
  if (steps.size() < 2) throw InputError("", "scan", "a closed turn needs at least 2 steps");
  double sum = 0.0, total_variance = 0.0;
  bool weighted = true;
  for (const StepRotation& s : steps) {
    sum += s.yaw_rad;
    if (!(s.variance_rad2 > 0.0) || !std::isfinite(s.variance_rad2)) weighted = false;
    total_variance += s.variance_rad2;
  }
  LoopCorrectedHeadings out;
  out.turns = static_cast<int>(std::lround(sum / (2.0 * kPi)));
  out.loop_residual_rad = sum - out.turns * 2.0 * kPi;
  // Least-squares share of the residual: proportional to each step's variance.
  std::vector<StepRotation> corrected = steps;
  for (StepRotation& s : corrected) {
    const double share = weighted ? s.variance_rad2 / total_variance : 1.0 / steps.size();
    s.yaw_rad -= out.loop_residual_rad * share;
  }
  out.heading_rad = ChainHeadings(corrected);
  out.heading_sigma_rad.assign(steps.size(), 0.0);
  double partial = 0.0;
  for (size_t k = 1; k < steps.size() && weighted; ++k) {
    partial += steps[k - 1].variance_rad2;
    out.heading_sigma_rad[k] = std::sqrt(std::max(0.0, partial - partial * partial / total_variance));
  }
  return out;
}

}  // namespace rovio
