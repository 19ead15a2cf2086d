#pragma once

// The simulated Rovio: the synthetic world (datasets/) behind the robot's HTTP
// API on 127.0.0.1 only (docs/robot.md). Snapshots render the true pose and
// head at the current resolution with `rovio synth`'s image model (scan-frame
// light jitter, sensor noise, JPEG); ManualDrive moves the robot as
// robot/sim_motion.h models it, losing commands with probability `loss`;
// GetReport reflects the state. Test-only endpoints: POST /sim/place puts the
// robot at a pose, POST /sim/board holds the chessboard panel in the world.

#include <fstream>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/robot_params.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "robot/sim_motion.h"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace rovio {

struct SimRovioOptions {
  std::string world = "lab";      // built-in name or scene file
  std::string robot = "rovio-a";  // built-in name or parameter file
  uint64_t seed = 1;
  std::string user;      // both empty: user checking off
  std::string password;
  double loss = 0.0;     // probability that a ManualDrive command is acknowledged but not executed
  int latency_ms = 0;    // added before every reply
  std::string truth_log; // JSON lines, one per snapshot; empty: none
  bool log_requests = false;  // one line per request on stderr
  int resolution = 2;    // ChangeResolution ResType at power-on (the firmware's default)
  SimMotionOptions motion;
};

// The head pose at a GetReport head_position: the parameter file's down head at
// the low stop (204), its up head at the high one (65), interpolated between.
HeadPose SimHeadPose(const RobotParams& robot, double head_position);

// The robot's camera at another resolution: the intrinsics scaled with the image.
RobotParams SimCameraAt(const RobotParams& robot, int width, int height);

class SimRovio {
 public:
  // Loads the world and the robot; throws InputError naming the bad one.
  explicit SimRovio(SimRovioOptions options);
  ~SimRovio();
  SimRovio(const SimRovio&) = delete;
  SimRovio& operator=(const SimRovio&) = delete;

  // Listens on 127.0.0.1:port (0: a free port) in a thread of its own; returns
  // the port. Throws InputError when the port cannot be bound.
  int Start(int port);
  void Stop();

  // One request without a socket, answered as the server answers it (the
  // authorization check, then the route; 404 for other paths): for tests and
  // tests/fuzz. `target` is the path with an optional "?query", `body` a form body.
  struct Reply {
    int status = 200;
    std::string content_type;
    std::string body;
  };
  Reply Respond(const std::string& method, const std::string& target, const std::string& body = "",
                const std::string& authorization = "");

  const RobotParams& robot() const { return robot_; }
  const Scene& world() const { return world_; }
  // The true state now (for tests).
  Pose2D TruePose();
  double TrueHeadPosition();
  int snapshots() const;

 private:
  struct Snapshot;
  struct Route;  // what the server routes (and Respond too)
  double Now() const;
  bool Authorized(const httplib::Request& req) const;
  bool Refused(const httplib::Request& req, httplib::Response& res) const;  // the pre-routing check
  void HandleNav(const httplib::Request& req, httplib::Response& res);
  void HandleSnapshot(httplib::Response& res);
  void HandleSetting(const httplib::Request& req, httplib::Response& res, const std::string& key, int min, int max,
                     int SimRovio::*field);
  void HandlePlace(const httplib::Request& req, httplib::Response& res);
  void HandleBoard(const httplib::Request& req, httplib::Response& res);
  std::string ReportText(double t);
  std::string ManualDrive(const httplib::Request& req, double t);
  void LogTruth(const Snapshot& shot);

  SimRovioOptions options_;
  RobotParams robot_;
  Scene world_;
  std::unique_ptr<httplib::Server> server_;
  std::vector<Route> routes_;
  std::thread thread_;
  std::string expected_authorization_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();

  mutable std::mutex mutex_;  // everything below
  std::shared_ptr<const Renderer> renderer_;  // the world, with the chessboard panel when one is held
  SimMotion motion_;
  std::mt19937_64 rng_;        // lost commands, report noise
  std::mt19937_64 light_rng_;  // per-snapshot light
  int resolution_ = 2;
  int compression_ = 2;
  int brightness_ = 6;
  int frame_rate_ = 30;
  bool headlight_ = false;
  bool ir_ = false;
  int snapshot_count_ = 0;

  std::mutex log_mutex_;
  std::ofstream truth_log_;
};

}  // namespace rovio
