#pragma once

// The simulated Rovio's test-only endpoints (robot/sim_rovio.h, docs/robot.md):
// POST /sim/place puts the robot at a pose, POST /sim/board holds the
// chessboard panel in the world. A real Rovio has neither: they answer 404
// there, which is a RovioError here.

#include <string>

#include "core/camera_model.h"
#include "robot/rovio_client.h"

namespace rovio {

// The panel's pose as /sim/board takes it: its centre in the world frame, and
// yaw, pitch, roll (degrees) from the upright panel facing -x.
struct SimBoardPose {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};

class SimControl {
 public:
  // The address, credentials and timeout of `options`.
  explicit SimControl(const RovioClientOptions& options);

  // The robot at `pose` at rest, its head at the stop `head`.
  void Place(const Pose2D& pose, HeadPosition head);
  void HoldBoard(const SimBoardPose& pose);
  void RemoveBoard();

 private:
  void Post(const std::string& path, const std::string& body);

  RovioClientOptions options_;
};

}  // namespace rovio
