#pragma once

// A robot with two undistorted heads, no roll or yaw, for geometry worked out
// by hand: a wall square ahead at forward distance X is seen in every column
// at the row
//   v = cy + fy tan(atan((h - z) / d) - pitch),  d = X - forward offset,
// for a point at height z on it (z = 0: its base).

#include <cmath>

#include "core/robot_params.h"

namespace rovio {

inline constexpr double kTwoHeadsDegree = 3.14159265358979323846 / 180.0;

inline RobotParams TwoHeads() {
  RobotParams p;
  p.robot = "test";
  p.camera = {700.0, 700.0, 319.5, 239.5, {}};
  p.down = {0.09, 9.0, 0.04, 0.0, 0.0, 0.0};
  p.up = {0.15, 5.5, 0.055, 0.0, 0.0, 0.0};
  p.hfov_deg = 49.0;
  return p;
}

inline double RowOf(const RobotParams& p, const HeadPose& head, double wall_x_m, double z_m) {
  const double d = wall_x_m - head.forward_m;
  return p.camera.cy + p.camera.fy * std::tan(std::atan((head.height_m - z_m) / d) - head.pitch_deg * kTwoHeadsDegree);
}

}  // namespace rovio
