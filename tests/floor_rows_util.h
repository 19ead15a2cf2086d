#pragma once

// Hand points for the floor fit: the image row of a floor point straight ahead
// of a head, projected by core's camera model (shared by the calibrate tests).

#include <Eigen/Core>
#include <string>

#include "core/camera_model.h"
#include "core/robot_params.h"

namespace rovio {

// The row of the floor point d straight ahead of `head` (CameraToRobot + CameraModel::Project).
inline double RowAhead(const RobotParams& robot, Head head, double d) {
  const HeadPose& pose = robot.head(head);
  const Eigen::Vector3d camera = CameraToRobot(pose).inverse() * Eigen::Vector3d(pose.forward_m + d, pose.lateral_m, 0);
  return CameraModel(robot.camera, robot.width, robot.height).Project(camera).y();
}

// Points of `robot` as a person would record them: each head at its own
// distances, the stereo pairs on the down lines (a points CSV, docs/calibration.md).
inline std::string HandPointsCsv(const RobotParams& robot) {
  std::string csv = "distance_m,head,row,row_up\n";
  const double up_ahead = robot.up.forward_m - robot.down.forward_m;
  for (double d : {0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.3, 1.6, 2.0, 2.5, 3.0}) {
    const double up = RowAhead(robot, Head::kUp, d - up_ahead);
    csv += std::to_string(d) + ",down," + std::to_string(RowAhead(robot, Head::kDown, d)) + "," +
           (up < 479.0 ? std::to_string(up) : std::string()) + "\n";
    if (up < 479.0) csv += std::to_string(d - up_ahead) + ",up," + std::to_string(up) + ",\n";
  }
  return csv;
}

}  // namespace rovio
