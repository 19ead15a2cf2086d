#pragma once

// Robot headings over a 360-degree scan from the rotations measured between
// consecutive images, with the residual of the closed turn spread over the
// steps (the second paper turned 18 x 20 deg and measured each step with SIFT;
// the images of the last step and the first close the loop).

#include <vector>

namespace rovio {

struct StepRotation {
  double yaw_rad = 0.0;        // measured turn from image k to image k + 1 (the last: to image 0)
  double variance_rad2 = 0.0;  // > 0: weight of the step when spreading the residual; 0: equal weights
};

struct LoopCorrectedHeadings {
  std::vector<double> heading_rad;  // per step, relative to step 0 (heading_rad[0] = 0)
  double loop_residual_rad = 0.0;   // measured sum minus the nearest whole number of turns
  int turns = 0;                    // whole turns the measured sum is closest to
  // Per step, the standard deviation of heading_rad[k] given the steps'
  // variances and the closed turn: the sum of the first k variances V_k less
  // V_k^2 / V (V their total), the variance of a partial sum of independent
  // errors whose whole sum is known. All 0 without variances.
  std::vector<double> heading_sigma_rad;
};

// `steps` holds N rotations for N images: k -> k + 1 for k < N - 1 and the
// closing N - 1 -> 0. The residual is removed in proportion to each step's
// variance (equal shares when no variances are given), so the corrected
// rotations add up to exactly `turns` full turns.
LoopCorrectedHeadings CorrectLoop(const std::vector<StepRotation>& steps);

// Headings by chaining the measured rotations of images 0..N-1 without any
// loop closure (what the papers' robots did).
std::vector<double> ChainHeadings(const std::vector<StepRotation>& steps);

}  // namespace rovio
