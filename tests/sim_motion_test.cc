// The simulated Rovio's motion model (robot/sim_motion.h) against hand-worked
// values: turn angles and durations, pulse lengths, head travel, and a drive
// stopped by the walls of the `range` world (docs/synthetic_world.md).

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "robot/rovio_report.h"
#include "robot/sim_motion.h"

namespace rovio {
namespace {

SimMotionOptions Exact() {
  SimMotionOptions o;
  o.turn_error_deg = 0.0;
  o.drive_error_fraction = 0.0;
  return o;
}

TEST(SimMotion, TwentyDegreeTurnsTakeTime) {
  SimMotion m(nullptr, Exact(), 1);
  EXPECT_EQ(m.Drive(0.0, 17, 5, std::nullopt), kRovioSuccess);
  // 57 deg/s: half-way (10 deg) after 10/57 s, done after 20/57 s.
  EXPECT_NEAR(RadToDeg(m.PoseAt(10.0 / 57.0).yaw_rad), 10.0, 1e-9);
  EXPECT_TRUE(m.Moving(10.0 / 57.0));
  EXPECT_NEAR(RadToDeg(m.PoseAt(1.0).yaw_rad), 20.0, 1e-9);
  EXPECT_FALSE(m.Moving(1.0));
  EXPECT_EQ(m.Drive(1.0, 18, 5, std::nullopt), kRovioSuccess);  // right: clockwise
  EXPECT_NEAR(RadToDeg(m.PoseAt(2.0).yaw_rad), 0.0, 1e-9);
  // angle=7: (7 + 1) * 11.25 = 90 degrees.
  EXPECT_EQ(m.Drive(2.0, 17, 5, 7), kRovioSuccess);
  EXPECT_NEAR(RadToDeg(m.PoseAt(4.0).yaw_rad), 90.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.PoseAt(4.0).x_m, 0.0);
}

TEST(SimMotion, TurnErrorsHaveTheGivenSpread) {
  SimMotionOptions o;
  o.turn_error_deg = 3.0;
  SimMotion m(nullptr, o, 7);
  std::vector<double> turns;
  double t = 0.0, yaw = 0.0;
  for (int i = 0; i < 400; ++i, t += 1.0) {
    m.Drive(t, 17, 5, std::nullopt);
    const double now = RadToDeg(m.PoseAt(t + 1.0).yaw_rad);
    turns.push_back(now - yaw);
    yaw = now;
  }
  const double mean = std::accumulate(turns.begin(), turns.end(), 0.0) / turns.size();
  double var = 0.0;
  for (double x : turns) var += (x - mean) * (x - mean);
  const double sd = std::sqrt(var / (turns.size() - 1));
  // Standard errors: 3/sqrt(400) = 0.15 for the mean, about 0.11 for the sd.
  EXPECT_NEAR(mean, 20.0, 0.6);
  EXPECT_NEAR(sd, 3.0, 0.45);
}

TEST(SimMotion, StraightDrivesComeInPulses) {
  SimMotion m(nullptr, Exact(), 1);
  // One pulse at speed 1: 0.3 m/s for 0.1 s = 3 cm, then the robot stands.
  m.Drive(0.0, 1, 1, std::nullopt);
  EXPECT_NEAR(m.PoseAt(0.05).x_m, 0.015, 1e-9);
  EXPECT_NEAR(m.PoseAt(1.0).x_m, 0.03, 1e-9);
  // 13 pulses 100 ms apart (the mobile web UI's forward tap): 39 cm.
  m.Place(0.0, Pose2D{}, kHeadPositionDown);
  for (int i = 0; i < 13; ++i) m.Drive(0.1 * i, 1, 1, std::nullopt);
  EXPECT_NEAR(m.PoseAt(5.0).x_m, 0.39, 1e-9);
  // Speed 10 is the slowest: a tenth.
  m.Place(0.0, Pose2D{0, 0, kPi / 2}, kHeadPositionDown);
  m.Drive(0.0, 1, 10, std::nullopt);
  EXPECT_NEAR(m.PoseAt(1.0).y_m, 0.003, 1e-9);  // facing +y
  EXPECT_NEAR(m.PoseAt(1.0).x_m, 0.0, 1e-9);
  // Straight left (strafe) moves along +y of the robot: -x of the world here.
  m.Drive(1.0, 3, 1, std::nullopt);
  EXPECT_NEAR(m.PoseAt(2.0).x_m, -0.03, 1e-9);
}

TEST(SimMotion, StopEndsAPulseEarly) {
  SimMotion m(nullptr, Exact(), 1);
  m.Drive(0.0, 2, 1, std::nullopt);  // backwards
  m.Stop(0.05);
  EXPECT_NEAR(m.PoseAt(1.0).x_m, -0.015, 1e-9);
}

TEST(SimMotion, HeadTravelsBetweenItsStops) {
  SimMotionOptions o = Exact();
  o.head_travel_s = 1.0;
  SimMotion m(nullptr, o, 1);
  m.Place(0.0, Pose2D{}, kHeadPositionDown);
  EXPECT_EQ(m.Drive(0.0, 11, std::nullopt, std::nullopt), kRovioSuccess);  // up
  EXPECT_DOUBLE_EQ(m.HeadPositionAt(0.5), (204.0 + 65.0) / 2);
  EXPECT_DOUBLE_EQ(m.HeadPositionAt(1.0), 65.0);
  m.Drive(2.0, 13, std::nullopt, std::nullopt);  // middle: 72 counts of 139 take 72/139 s
  EXPECT_NEAR(m.HeadPositionAt(2.0 + 36.0 / 139.0), 65.0 + 36.0, 1e-9);
  EXPECT_DOUBLE_EQ(m.HeadPositionAt(3.0), 137.0);
  // A head command while the head moves starts from where it is.
  m.Drive(4.0, 12, std::nullopt, std::nullopt);
  m.Drive(4.1, 11, std::nullopt, std::nullopt);
  EXPECT_NEAR(m.HeadPositionAt(4.1), 137.0 + 13.9, 1e-9);
  EXPECT_DOUBLE_EQ(m.HeadPositionAt(9.0), 65.0);
}

TEST(SimMotion, BadParametersGetTheRobotsCodes) {
  SimMotion m(nullptr, Exact(), 1);
  EXPECT_EQ(m.Drive(0.0, 1, std::nullopt, std::nullopt), kRovioNoParameter);
  EXPECT_EQ(m.Drive(0.0, 1, 0, std::nullopt), kRovioParameterOutOfRange);
  EXPECT_EQ(m.Drive(0.0, 1, 11, std::nullopt), kRovioParameterOutOfRange);
  EXPECT_EQ(m.Drive(0.0, 15, 5, std::nullopt), kRovioParameterOutOfRange);
  EXPECT_EQ(m.Drive(0.0, 17, 5, 16), kRovioParameterOutOfRange);
  EXPECT_EQ(m.Drive(0.0, -1, 5, std::nullopt), kRovioParameterOutOfRange);
  EXPECT_DOUBLE_EQ(m.PoseAt(5.0).yaw_rad, 0.0);
  EXPECT_DOUBLE_EQ(m.PoseAt(5.0).x_m, 0.0);
}

TEST(SimMotion, AWallStopsTheDrive) {
  // The `range` room's inner face is at x = 7 m; the body's radius is 0.16 m.
  const Scene range = LoadWorld("range");
  SimMotion m(&range, Exact(), 1);
  m.Place(0.0, Pose2D{6.0, 0.0, 0.0}, kHeadPositionDown);
  for (int i = 0; i < 60; ++i) m.Drive(0.1 * i, 1, 1, std::nullopt);  // 1.8 m of pulses
  const Pose2D end = m.PoseAt(10.0);
  EXPECT_NEAR(end.x_m, 7.0 - 0.16, 0.011);
  EXPECT_TRUE(m.Blocked());
  // Backing away is allowed.
  m.Drive(10.0, 2, 1, std::nullopt);
  EXPECT_NEAR(m.PoseAt(11.0).x_m, end.x_m - 0.03, 1e-9);
  EXPECT_FALSE(m.Blocked());
}

}  // namespace
}  // namespace rovio
