#pragma once

// Scenes and settings shared by the tests that render clean synthetic frames.

#include <string>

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

// Plain grey floor and a plain white face square to the robot at x = face_x,
// `face_width_m` wide, in a plain room x [room_x0, room_x1], y [-room_half_y,
// room_half_y]; no shadows, so the face's base is a clean step edge.
inline Scene PlainFaceScene(double face_x, double face_width_m = 6.0, double room_x0 = -2.0, double room_x1 = 8.0,
                            double room_half_y = 5.0) {
  const Json json = {
      {"format", "rovio-scene"},
      {"version", 1},
      {"name", "face"},
      {"materials",
       {{"grey", {{"texture", "plain"}, {"colors", {{0.3, 0.3, 0.3}}}}},
        {"white", {{"texture", "plain"}, {"colors", {{0.95, 0.95, 0.95}}}}}}},
      {"floor", {{"material", "grey"}}},
      {"lighting", {{"contact_shadow", 0.0}, {"under_shadow", 0.0}}},
      {"objects",
       {{{"type", "room"}, {"x_m", {room_x0, room_x1}}, {"y_m", {-room_half_y, room_half_y}}, {"material", "grey"}},
        {{"type", "box"},
         {"center", {face_x + 0.05, 0.0}},
         {"size_m", {0.1, face_width_m, 1.5}},
         {"material", "white"}}}}};
  return SceneFromJson(json, "test:face");
}

}  // namespace rovio
