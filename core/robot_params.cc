#include "core/robot_params.h"

#include <cmath>

#include "core/atomic_file.h"

namespace rovio {
namespace {

constexpr double kPi = 3.14159265358979323846;

HeadPose HeadPoseFromJson(const JsonFields& f) {
  f.RejectUnknownKeys({"height_m", "pitch_deg", "forward_m", "lateral_m", "yaw_deg", "roll_deg"});
  HeadPose head;
  head.height_m = f.Number("height_m", 1e-3, 5.0);
  head.pitch_deg = f.Number("pitch_deg", -89.0, 89.0);
  head.forward_m = f.Number("forward_m", -2.0, 2.0);
  head.lateral_m = f.NumberOr("lateral_m", 0.0, -1.0, 1.0);
  head.yaw_deg = f.NumberOr("yaw_deg", 0.0, -45.0, 45.0);
  head.roll_deg = f.NumberOr("roll_deg", 0.0, -45.0, 45.0);
  return head;
}

Json HeadPoseToJson(const HeadPose& head) {
  return Json{{"height_m", head.height_m}, {"pitch_deg", head.pitch_deg},
              {"forward_m", head.forward_m}, {"lateral_m", head.lateral_m},
              {"yaw_deg", head.yaw_deg},   {"roll_deg", head.roll_deg}};
}

}  // namespace

const char* HeadName(Head head) { return head == Head::kDown ? "down" : "up"; }

Head ParseHead(const std::string& name, const std::string& file, const std::string& field) {
  if (name == "down") return Head::kDown;
  if (name == "up") return Head::kUp;
  throw InputError(file, field, "unknown value \"" + name + "\" (expected down|up)");
}

double PinholeHfovDeg(double fx, int width) {
  return 2.0 * std::atan(0.5 * width / fx) * 180.0 / kPi;
}

RobotParams RobotParamsFromJson(const Json& json, const std::string& file) {
  const JsonFields top(json, file);
  std::set<std::string> known = {"format", "version", "robot", "image", "camera", "heads",
                                 "hfov_deg"};
  for (const char* section : kRobotParamsSections) known.insert(section);
  top.RejectUnknownKeys(known);
  if (top.String("format") != "rovio-params") {
    top.Fail("format", "expected \"rovio-params\", found \"" + top.String("format") + "\"");
  }
  const int version = top.Integer("version");
  if (version != kRobotParamsVersion) {
    top.Fail("version", "unsupported version " + std::to_string(version) + " (this build reads " +
                            std::to_string(kRobotParamsVersion) + ")");
  }

  RobotParams params;
  params.robot = top.String("robot");
  if (params.robot.empty()) top.Fail("robot", "must not be empty");

  const JsonFields image = top.Object("image");
  image.RejectUnknownKeys({"width", "height"});
  params.width = image.Integer("width", 16, 20000);
  params.height = image.Integer("height", 16, 20000);

  const JsonFields camera = top.Object("camera");
  camera.RejectUnknownKeys({"fx", "fy", "cx", "cy", "distortion"});
  params.camera.fx = camera.Number("fx", 1.0, 1e6);
  params.camera.fy = camera.Number("fy", 1.0, 1e6);
  params.camera.cx = camera.Number("cx", 0.0, params.width);
  params.camera.cy = camera.Number("cy", 0.0, params.height);
  const std::vector<double> distortion = camera.Numbers("distortion", 5, -100.0, 100.0);
  std::copy(distortion.begin(), distortion.end(), params.camera.distortion.begin());

  const JsonFields heads = top.Object("heads");
  heads.RejectUnknownKeys({"down", "up"});
  params.down = HeadPoseFromJson(heads.Object("down"));
  params.up = HeadPoseFromJson(heads.Object("up"));

  params.hfov_deg = top.Number("hfov_deg", 1.0, 179.0);

  for (const char* section : kRobotParamsSections) {
    if (top.Has(section)) params.sections[section] = top.Raw(section);
  }
  return params;
}

Json RobotParamsToJson(const RobotParams& params) {
  Json json = {
      {"format", "rovio-params"},
      {"version", kRobotParamsVersion},
      {"robot", params.robot},
      {"image", {{"width", params.width}, {"height", params.height}}},
      {"camera",
       {{"fx", params.camera.fx},
        {"fy", params.camera.fy},
        {"cx", params.camera.cx},
        {"cy", params.camera.cy},
        {"distortion", params.camera.distortion}}},
      {"heads", {{"down", HeadPoseToJson(params.down)}, {"up", HeadPoseToJson(params.up)}}},
      {"hfov_deg", params.hfov_deg},
  };
  for (auto it = params.sections.begin(); it != params.sections.end(); ++it) {
    json[it.key()] = it.value();
  }
  return json;
}

RobotParams LoadRobotParams(const std::string& path) {
  return RobotParamsFromJson(ReadJsonFile(path), path);
}

void SaveRobotParams(const std::string& path, const RobotParams& params) {
  WriteJsonAtomic(path, RobotParamsToJson(params));
}

}  // namespace rovio
