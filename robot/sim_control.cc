#include "robot/sim_control.h"

#include <httplib.h>

#include <cmath>
#include <sstream>

namespace rovio {
namespace {

std::string Number(double value) {
  std::ostringstream out;
  out.precision(9);
  out << value;
  return out.str();
}

}  // namespace

SimControl::SimControl(const RovioClientOptions& options) : options_(options) {}

void SimControl::Place(const Pose2D& pose, HeadPosition head) {
  Post("/sim/place", "x_m=" + Number(pose.x_m) + "&y_m=" + Number(pose.y_m) +
                         "&yaw_deg=" + Number(RadToDeg(pose.yaw_rad)) + "&head=" + HeadPositionName(head));
}

void SimControl::HoldBoard(const SimBoardPose& p) {
  Post("/sim/board", "x_m=" + Number(p.x_m) + "&y_m=" + Number(p.y_m) + "&z_m=" + Number(p.z_m) + "&yaw_deg=" +
                         Number(p.yaw_deg) + "&pitch_deg=" + Number(p.pitch_deg) + "&roll_deg=" + Number(p.roll_deg));
}

void SimControl::RemoveBoard() { Post("/sim/board", "remove=1"); }

void SimControl::Post(const std::string& path, const std::string& body) {
  const std::string address = options_.address.host + ":" + std::to_string(options_.address.port);
  httplib::Client http(options_.address.host, options_.address.port);
  const auto seconds = static_cast<time_t>(options_.timeout_s);
  const auto micros = static_cast<time_t>((options_.timeout_s - seconds) * 1e6);
  http.set_connection_timeout(seconds, micros);
  http.set_read_timeout(seconds, micros);
  if (!options_.user.empty()) http.set_basic_auth(options_.user, options_.password);
  const httplib::Result result = http.Post(path, body, "application/x-www-form-urlencoded");
  if (!result) {
    throw RovioError(RovioError::Kind::kConnection, address, "POST " + path, httplib::to_string(result.error()));
  }
  if (result->status != 200) {
    throw RovioError(
        result->status == 401 ? RovioError::Kind::kUnauthorized : RovioError::Kind::kHttpStatus, address,
        "POST " + path,
        "HTTP " + std::to_string(result->status) + (result->status == 404 ? " (not a simulated Rovio?)" : ""));
  }
}

}  // namespace rovio
