#pragma once

// The parameter file ("rovio-params", version 1): one robot's camera and head
// geometry. The same format holds a synthetic robot's true parameters, the
// workbench's fitted parameters and what the runtime mapper reads.
// docs/params.md documents every field.

#include <array>
#include <string>

#include "core/json_fields.h"

namespace rovio {

enum class Head { kDown, kUp };

const char* HeadName(Head head);  // "down" / "up"
Head ParseHead(const std::string& name, const std::string& file, const std::string& field);

struct CameraIntrinsics {
  double fx = 0.0;  // pixels
  double fy = 0.0;
  double cx = 0.0;  // principal point, pixels (OpenCV convention: pixel centres at integers)
  double cy = 0.0;
  std::array<double, 5> distortion{};  // k1, k2, p1, p2, k3 (OpenCV order)
};

// Where one head position puts the camera, in the robot frame (x forward, y left,
// z up, origin on the floor at the robot's rotation centre).
struct HeadPose {
  double height_m = 0.0;   // camera centre above the floor
  double pitch_deg = 0.0;  // > 0 looks down
  double forward_m = 0.0;  // camera centre ahead of the rotation centre
  double lateral_m = 0.0;  // camera centre left of the rotation centre (head-arm shift)
  double yaw_deg = 0.0;    // > 0 looks left
  double roll_deg = 0.0;   // about the optical axis, > 0 turns the camera clockwise seen from behind
};

struct RobotParams {
  std::string robot;
  int width = 640;
  int height = 480;
  CameraIntrinsics camera;
  HeadPose down;
  HeadPose up;
  double hfov_deg = 0.0;
  // Sections that later modules own (ranging curves, colour table, provenance);
  // kept as they are so that a load/save round trip loses nothing.
  Json sections = Json::object();

  const HeadPose& head(Head h) const { return h == Head::kDown ? down : up; }
  HeadPose& head(Head h) { return h == Head::kDown ? down : up; }
};

inline constexpr int kRobotParamsVersion = 1;

// Top-level keys besides the required ones that a parameter file may carry.
inline constexpr std::array<const char*, 4> kRobotParamsSections = {"ranging", "colors", "source",
                                                                    "notes"};

RobotParams RobotParamsFromJson(const Json& json, const std::string& file);
Json RobotParamsToJson(const RobotParams& params);
RobotParams LoadRobotParams(const std::string& path);
void SaveRobotParams(const std::string& path, const RobotParams& params);  // atomic

// Horizontal field of view of an undistorted pinhole with this fx over the full width.
double PinholeHfovDeg(double fx, int width);

}  // namespace rovio
