#pragma once

// Scenes and settings shared by the tests that render clean synthetic frames.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"

namespace rovio {

// A built-in robot with its lens distortion removed (what --clean renders).
inline RobotParams CleanRobot(const std::string& name) {
  RobotParams robot = LoadRobot(name);
  robot.camera.distortion = {0, 0, 0, 0, 0};
  return robot;
}

// No sensor noise or webcam blur; 2x2 supersampling unless asked otherwise.
inline RenderOptions CleanRenderOptions(int supersample = 2) {
  RenderOptions options;
  options.supersample = supersample;
  options.sensor_effects = false;
  return options;
}

// CleanRenderOptions with 4x4 supersampling and no vignetting: geometry to
// a tenth of a pixel.
inline RenderOptions ExactOptions() {
  RenderOptions options = CleanRenderOptions(4);
  options.vignetting = 0.0;
  return options;
}

// The image's grey levels as floats.
inline cv::Mat1f Grey(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Mat1f out;
  grey.convertTo(out, CV_32F);
  return out;
}

// A plain white face square to the robot at x = face_x, `face_width_m` wide,
// in a plain grey room x [room_x0, room_x1], y [-room_half_y, room_half_y], on a
// floor of `floor_material` (a built-in material name or "grey"), its base
// darkened by `contact_shadow`.
inline Scene FaceSceneOnFloor(double face_x, const std::string& floor_material, double contact_shadow,
                              double face_width_m = 6.0, double room_x0 = -2.0, double room_x1 = 8.0,
                              double room_half_y = 5.0) {
  const Json json = {
      {"format", "rovio-scene"},
      {"version", 1},
      {"name", "face"},
      {"materials",
       {{"grey", {{"texture", "plain"}, {"colors", {{0.3, 0.3, 0.3}}}}},
        {"white", {{"texture", "plain"}, {"colors", {{0.95, 0.95, 0.95}}}}}}},
      {"floor", {{"material", floor_material}}},
      {"lighting", {{"contact_shadow", contact_shadow}, {"under_shadow", 0.0}}},
      {"objects",
       {{{"type", "room"}, {"x_m", {room_x0, room_x1}}, {"y_m", {-room_half_y, room_half_y}}, {"material", "grey"}},
        {{"type", "box"},
         {"center", {face_x + 0.05, 0.0}},
         {"size_m", {0.1, face_width_m, 1.5}},
         {"material", "white"}}}}};
  return SceneFromJson(json, "test:face");
}

// Plain grey floor and no shadows, so the face's base is a clean step edge.
inline Scene PlainFaceScene(double face_x, double face_width_m = 6.0, double room_x0 = -2.0, double room_x1 = 8.0,
                            double room_half_y = 5.0) {
  return FaceSceneOnFloor(face_x, "grey", 0.0, face_width_m, room_x0, room_x1, room_half_y);
}

// Median |a - b| over the columns where both have a row (their number in
// *count); NaN when none.
inline double MedianAbsDifference(const std::vector<double>& a, const std::vector<double>& b, int* count) {
  std::vector<double> d;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isnan(a[i]) && !std::isnan(b[i])) d.push_back(std::abs(a[i] - b[i]));
  }
  *count = static_cast<int>(d.size());
  if (d.empty()) return std::nan("");
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace rovio
