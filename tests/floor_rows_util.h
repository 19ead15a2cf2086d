#pragma once

// Hand points for the floor fit: the image row of a floor point straight ahead
// of a head, projected by core's camera model (shared by the calibrate tests).

#include <Eigen/Core>

#include "core/camera_model.h"
#include "core/robot_params.h"

namespace rovio {

// The row of the floor point d straight ahead of `head` (CameraToRobot + CameraModel::Project).
inline double RowAhead(const RobotParams& robot, Head head, double d) {
  const HeadPose& pose = robot.head(head);
  const Eigen::Vector3d camera = CameraToRobot(pose).inverse() * Eigen::Vector3d(pose.forward_m + d, pose.lateral_m, 0);
  return CameraModel(robot.camera, robot.width, robot.height).Project(camera).y();
}

}  // namespace rovio
