#pragma once

// An HTTP client for the WowWee Rovio (docs/robot.md): snapshots, GetReport,
// ManualDrive (head, 20-degree and angle= turns, pulsed straight drives), stop,
// camera settings and the headlight. One request at a time, with a timeout and
// bounded retries; every failure is a RovioError naming the robot, the request
// and what went wrong. Credentials are sent in the Authorization header only
// and never appear in a message.

#include <opencv2/core.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "robot/rovio_report.h"

namespace httplib {
class Client;
}

namespace rovio {

// "rovio at HOST:PORT: REQUEST: PROBLEM", e.g.
// "rovio at 127.0.0.1:8080: /rev.cgi action 18: timed out after 2 s (3 tries)".
class RovioError : public std::runtime_error {
 public:
  enum class Kind {
    kConnection,    // nothing answered, or the connection broke
    kTimeout,       // no reply within the timeout
    kUnauthorized,  // HTTP 401: user checking is on and the credentials are missing or wrong
    kHttpStatus,    // another HTTP status than 200
    kBadReply,      // a reply that is not what the robot sends (HTML page, truncated JPEG, ...)
    kRobotCode,     // the robot answered with a response code other than SUCCESS
    kHeadNotMoved,  // head_position did not reach the commanded position
  };
  RovioError(Kind kind, const std::string& address, const std::string& request, const std::string& problem);

  Kind kind() const { return kind_; }
  const std::string& request() const { return request_; }
  const std::string& problem() const { return problem_; }

 private:
  Kind kind_;
  std::string request_;
  std::string problem_;
};

struct RovioAddress {
  std::string host;
  int port = 80;
};

// "HOST", "HOST:PORT" or "http://HOST[:PORT][/]". Throws InputError (field --rovio).
RovioAddress ParseRovioAddress(const std::string& text);

struct RovioClientOptions {
  RovioAddress address{"127.0.0.1", 80};
  std::string user;      // empty: no Authorization header (user checking off)
  std::string password;
  double timeout_s = 2.0;      // per try: connecting, and each read; a whole try is cut at twice this
  int tries = 3;               // a failed request is sent at most this many times
  double retry_pause_s = 0.1;  // between tries
  // There is no completion signal: how long to wait for a motion to finish.
  double head_wait_s = 1.0;
  double turn_wait_s = 0.35;   // per 20 degrees
  double pulse_interval_s = 0.15;  // between straight-drive pulses
  double pulse_m_at_speed_1 = 0.03;  // distance of one pulse at speed 1 (the fastest)
};

// ManualDrive codes (drive=D).
enum class DriveCode : int {
  kStop = 0,
  kForward = 1,
  kBackward = 2,
  kLeft = 3,  // straight left (strafe)
  kRight = 4,
  kRotateLeft = 5,
  kRotateRight = 6,
  kForwardLeft = 7,
  kForwardRight = 8,
  kBackwardLeft = 9,
  kBackwardRight = 10,
  kHeadUp = 11,
  kHeadDown = 12,
  kHeadMiddle = 13,
  kTurnLeft20 = 17,
  kTurnRight20 = 18,
};

enum class HeadPosition { kDown, kMiddle, kUp };
const char* HeadPositionName(HeadPosition head);  // "down", "middle", "up"
// Whether a GetReport head_position is at `head` (low ~204, middle 135-140, high ~65).
bool HeadPositionReached(HeadPosition head, int head_position);

// May be shared between threads: its requests go out one at a time.
class RovioClient {
 public:
  explicit RovioClient(RovioClientOptions options);
  ~RovioClient();
  RovioClient(const RovioClient&) = delete;
  RovioClient& operator=(const RovioClient&) = delete;

  // "127.0.0.1:8080": the robot as messages name it.
  std::string address() const;

  // One camera frame, BGR. Checked: a JPEG (not an HTML page), complete, and of
  // the size of the resolution last set or reported (any Rovio size before that).
  cv::Mat Snapshot();
  // Snapshots returned so far (their order: a simulator's truth log lines, when no request was retried).
  int snapshots_taken() const { return snapshots_taken_; }

  RovioReport GetReport();

  // One ManualDrive request; a response code other than SUCCESS is a RovioError.
  void ManualDrive(DriveCode drive, int speed, std::optional<int> angle = std::nullopt);

  // Moves the head and confirms it by head_position, resending once if it did not move.
  void MoveHead(HeadPosition head);
  // A 20-degree turn (counter-clockwise for left), then the wait for it to finish.
  void Turn20(bool left);
  // A larger turn: angle=A turns about (A + 1) * 11.25 degrees (A in 1..15).
  void TurnAngle(bool left, int angle_code);
  // Drives `distance_m` straight (negative: backwards) in pulses at `speed`
  // (1 fastest .. 10), then stops. The pulse count is from the nominal pulse
  // length: the robot's real distance differs and only vision can tell.
  int DriveStraight(double distance_m, int speed);
  void Stop();        // action 33
  void ResetNav();    // action 17

  void SetResolution(int res_type);      // 0..3 (RovioResolutionSize)
  void SetBrightness(int brightness);    // 0..6
  void SetCompression(int ratio);        // 0..2
  void SetHeadlight(bool on);

 private:
  struct Reply {
    int status = 0;
    std::string content_type;
    std::string body;
  };
  // Sends GET `target` with retries; throws RovioError (named `request`) when no
  // try succeeds. `validate` throws ReplyFormatError for a bad reply (a retry).
  Reply Request(const std::string& target, const std::string& request,
                const std::function<void(const Reply&)>& validate);
  Reply NavCommand(const std::string& query, const std::string& request);
  void Wait(double seconds) const;
  void CheckSize(const cv::Mat& image) const;  // throws ReplyFormatError

  RovioClientOptions options_;
  std::unique_ptr<httplib::Client> http_;
  std::mutex mutex_;  // one request at a time: concurrent requests can get each other's replies
  // Shared by the threads that may use one client.
  std::atomic<int> resolution_{-1};  // last set or reported; -1 unknown
  std::atomic<unsigned> snapshot_counter_{0};
  std::atomic<int> snapshots_taken_{0};

  // The watchdog: stops the try in flight at twice its timeout
  // (httplib's timeouts hold per read only, so a reply dripping a byte a
  // second would never end). Guarded by watch_mutex_.
  void Watch();
  std::mutex watch_mutex_;
  std::condition_variable watch_cv_;
  std::optional<std::chrono::steady_clock::time_point> watch_deadline_;
  bool watch_fired_ = false;
  bool watch_stop_ = false;
  std::thread watchdog_;  // last: started once the members above exist
};

}  // namespace rovio
