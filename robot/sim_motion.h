#pragma once

// How the simulated Rovio moves (robot/sim_rovio.h): ManualDrive commands
// become motions that take time, as on the real robot. Straight drives and
// rotations by speed come in short pulses; the 20-degree and angle= turns are
// one command each, with a random error; the head travels between its stops;
// a drive stops where the robot's body would touch an obstacle. Time is passed
// in explicitly (seconds on any monotonic clock), so the model is testable
// without waiting.

#include <optional>
#include <random>

#include "core/camera_model.h"
#include "datasets/scene.h"

namespace rovio {

// head_position values of GetReport at the head's stops.
inline constexpr double kHeadPositionDown = 204.0;
inline constexpr double kHeadPositionMiddle = 137.0;
inline constexpr double kHeadPositionUp = 65.0;

struct SimMotionOptions {
  double turn_error_deg = 3.0;        // Gaussian error of a 20-degree turn (larger turns: scaled by sqrt)
  double turn_rate_deg_s = 57.0;      // about 350 ms per 20-degree step
  double pulse_s = 0.1;               // how long one drive pulse runs the motors
  double speed1_m_s = 0.3;            // straight speed at speed 1 (fastest): ~3 cm per pulse
  double speed1_rad_s = 2.0;          // rotation by speed (D = 5/6) at speed 1
  double drive_error_fraction = 0.05; // Gaussian error of each pulse's length
  double head_travel_s = 1.0;         // from the low stop to the high one
  double body_radius_m = 0.16;        // a drive stops this close to an obstacle footprint
};

class SimMotion {
 public:
  // `scene` (may be null: no collisions) must outlive the model.
  SimMotion(const Scene* scene, SimMotionOptions options, uint64_t seed);

  // The response code of ManualDrive (drive, speed 1..10, angle or none) at time t.
  int Drive(double t, int drive, std::optional<int> speed, std::optional<int> angle);
  // Ends any motion at time t where the robot is then (action 33, action 17, D = 0).
  void Stop(double t);
  // Puts the robot at `pose` with the head at `head_position`, at rest.
  void Place(double t, const Pose2D& pose, double head_position);

  // The state at time t (t not earlier than any earlier call's).
  Pose2D PoseAt(double t);
  double HeadPositionAt(double t);
  bool Moving(double t);
  // Whether the last drive was stopped by an obstacle.
  bool Blocked() const { return blocked_; }

 private:
  struct Motion {
    double start_t = 0.0;
    double end_t = 0.0;
    Pose2D start;
    double forward_m_s = 0.0;  // robot-frame velocity
    double left_m_s = 0.0;
    double yaw_rad_s = 0.0;
  };
  void Advance(double t);
  void StartMotion(double t, double forward_m_s, double left_m_s, double yaw_rad_s, double duration_s);
  bool Clear(const Pose2D& pose) const;

  const Scene* scene_;
  SimMotionOptions options_;
  std::mt19937_64 rng_;
  Pose2D pose_;
  std::optional<Motion> motion_;
  bool blocked_ = false;
  double head_from_ = kHeadPositionDown, head_to_ = kHeadPositionDown;
  double head_start_t_ = 0.0, head_end_t_ = 0.0;
};

}  // namespace rovio
