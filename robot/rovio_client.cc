#include "robot/rovio_client.h"

#include <httplib.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/input_limits.h"

namespace rovio {
namespace {

using Clock = std::chrono::steady_clock;

std::string FormatSeconds(double seconds) {
  std::ostringstream out;
  out << seconds << " s";
  return out.str();
}

std::string FormatRovioError(const std::string& address, const std::string& request, const std::string& problem) {
  std::string message = "rovio at " + address + ": " + request + ": " + problem;
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return message;
}

bool IsJpeg(const std::string& body) {
  const auto byte = [&](size_t i) { return static_cast<unsigned char>(body[i]); };
  // SOI at the start, EOI at the end: a truncated transfer loses the EOI.
  return body.size() >= 4 && byte(0) == 0xFF && byte(1) == 0xD8 && byte(body.size() - 2) == 0xFF &&
         byte(body.size() - 1) == 0xD9;
}

std::string NavRequestName(int action) { return "/rev.cgi action " + std::to_string(action); }

void RequireRange(const char* what, int value, int min, int max) {
  if (value < min || value > max) {
    throw std::invalid_argument(std::string(what) + " " + std::to_string(value) + " is outside [" +
                                std::to_string(min) + ", " + std::to_string(max) + "]");
  }
}

}  // namespace

RovioError::RovioError(Kind kind, const std::string& address, const std::string& request, const std::string& problem)
    : std::runtime_error(FormatRovioError(address, request, problem)), kind_(kind), request_(request), problem_(problem) {}

RovioAddress ParseRovioAddress(const std::string& text) {
  std::string rest = text;
  if (rest.rfind("https://", 0) == 0) throw InputError("", "--rovio", "the Rovio speaks plain http, not https: \"" + text + "\"");
  if (rest.rfind("http://", 0) == 0) rest = rest.substr(7);
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  RovioAddress address;
  const size_t colon = rest.find(':');
  address.host = rest.substr(0, colon);
  if (address.host.empty() || !std::all_of(address.host.begin(), address.host.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-';
      })) {
    throw InputError("", "--rovio", "expected HOST[:PORT] or http://HOST[:PORT], found \"" + text + "\"");
  }
  if (colon != std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    int value = 0;
    const auto [ptr, error] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (port.empty() || error != std::errc() || ptr != port.data() + port.size() || value < 1 || value > 65535) {
      throw InputError("", "--rovio", "port \"" + port + "\" is not in [1, 65535]");
    }
    address.port = value;
  }
  return address;
}

const char* HeadPositionName(HeadPosition head) {
  switch (head) {
    case HeadPosition::kDown: return "down";
    case HeadPosition::kMiddle: return "middle";
    case HeadPosition::kUp: return "up";
  }
  return "?";
}

bool HeadPositionReached(HeadPosition head, int head_position) {
  // Seen on robots: low 202-204, middle 135-140, high ~65; a few counts of slack.
  switch (head) {
    case HeadPosition::kDown: return head_position >= 195;
    case HeadPosition::kMiddle: return head_position >= 125 && head_position <= 150;
    case HeadPosition::kUp: return head_position <= 80;
  }
  return false;
}

RovioClient::RovioClient(RovioClientOptions options)
    : options_(std::move(options)),
      http_(std::make_unique<httplib::Client>(options_.address.host, options_.address.port)) {
  const auto timeout = std::chrono::duration_cast<std::chrono::microseconds>(
      std::chrono::duration<double>(options_.timeout_s));
  http_->set_connection_timeout(timeout);
  http_->set_read_timeout(timeout);
  http_->set_write_timeout(timeout);
  http_->set_keep_alive(false);  // the robot's server is HTTP/1.0-style
  if (!options_.user.empty()) http_->set_basic_auth(options_.user, options_.password);
  watchdog_ = std::thread([this] { Watch(); });
}

RovioClient::~RovioClient() {
  {
    std::lock_guard<std::mutex> lock(watch_mutex_);
    watch_stop_ = true;
  }
  watch_cv_.notify_all();
  watchdog_.join();
}

void RovioClient::Watch() {
  std::unique_lock<std::mutex> lock(watch_mutex_);
  while (!watch_stop_) {
    if (!watch_deadline_) {
      watch_cv_.wait(lock);
    } else if (Clock::now() >= *watch_deadline_) {
      watch_deadline_.reset();
      watch_fired_ = true;
      http_->stop();  // shuts the socket of the request in flight: its read fails at once
    } else {
      watch_cv_.wait_until(lock, *watch_deadline_);
    }
  }
}

std::string RovioClient::address() const {
  return options_.address.host + ":" + std::to_string(options_.address.port);
}

RovioClient::Reply RovioClient::Request(const std::string& target, const std::string& request,
                                        const std::function<void(const Reply&)>& validate) {
  const int tries = std::max(1, options_.tries);
  RovioError::Kind kind = RovioError::Kind::kConnection;
  std::string problem;
  for (int attempt = 1; attempt <= tries; ++attempt) {
    if (attempt > 1) Wait(options_.retry_pause_s);
    const Clock::time_point start = Clock::now();
    // The body through a receiver, so that its size is bounded (core/input_limits.h).
    std::string body;
    bool too_large = false, cut = false;
    const auto limit = [&](size_t bytes) {
      too_large = too_large || bytes > kMaxRovioReplyBytes;
      return !too_large;
    };
    const httplib::Result result = [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      {
        std::lock_guard<std::mutex> watch(watch_mutex_);
        watch_fired_ = false;
        // httplib holds the timeout for connecting and for each read; the whole try gets twice
        // that, so that a reply that drips or never ends is cut (a slow render is not).
        watch_deadline_ = start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(2.0 * std::max(options_.timeout_s, 0.001)));
      }
      watch_cv_.notify_all();
      httplib::Result r = http_->Get(
          target.c_str(),
          [&](const httplib::Response& head) {
            const std::string length = head.get_header_value("Content-Length");
            return length.empty() || limit(std::strtoull(length.c_str(), nullptr, 10));
          },
          [&](const char* data, size_t size) {
            if (!limit(body.size() + size)) return false;
            body.append(data, size);
            return true;
          });
      std::lock_guard<std::mutex> watch(watch_mutex_);
      watch_deadline_.reset();
      cut = watch_fired_;
      return r;
    }();
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (!result && too_large) {
      kind = RovioError::Kind::kBadReply;
      problem = "bad reply: larger than " + std::to_string(kMaxRovioReplyBytes) +
                " bytes, the limit (core/input_limits.h)";
      continue;
    }
    if (!result && cut) {
      kind = RovioError::Kind::kTimeout;
      problem = "timed out: no complete reply within " + FormatSeconds(2.0 * options_.timeout_s);
      continue;
    }
    if (!result) {
      const httplib::Error error = result.error();
      const bool timed_out = error == httplib::Error::ConnectionTimeout ||
                             (error == httplib::Error::Read && elapsed >= 0.9 * options_.timeout_s);
      kind = timed_out ? RovioError::Kind::kTimeout : RovioError::Kind::kConnection;
      problem = timed_out ? "timed out after " + FormatSeconds(options_.timeout_s) : httplib::to_string(error);
      continue;
    }
    Reply reply{result->status, result->get_header_value("Content-Type"), std::move(body)};
    if (reply.status == 401) {
      throw RovioError(RovioError::Kind::kUnauthorized, address(), request,
                       options_.user.empty() ? "HTTP 401: user checking is on; give a user and password"
                                             : "HTTP 401: the user or password is wrong");
    }
    if (reply.status != 200) {
      kind = RovioError::Kind::kHttpStatus;
      problem = "HTTP status " + std::to_string(reply.status);
      continue;
    }
    try {
      validate(reply);
      return reply;
    } catch (const ReplyFormatError& e) {
      kind = RovioError::Kind::kBadReply;
      problem = std::string("bad reply: ") + e.what();
    }
  }
  throw RovioError(kind, address(), request,
                   problem + " (" + std::to_string(tries) + (tries == 1 ? " try)" : " tries)"));
}

RovioClient::Reply RovioClient::NavCommand(const std::string& query, const std::string& request) {
  int code = 0;
  Reply reply = Request("/rev.cgi?Cmd=nav&" + query, request, [&](const Reply& r) { code = ParseNavResponse(r.body); });
  if (code != kRovioSuccess) {
    throw RovioError(RovioError::Kind::kRobotCode, address(), request,
                     "response " + std::to_string(code) + " " + RovioResponseName(code));
  }
  return reply;
}

void RovioClient::Wait(double seconds) const {
  if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

void RovioClient::CheckSize(const cv::Mat& image) const {
  const int resolution = resolution_;
  if (resolution >= 0) {
    const ImageSize size = RovioResolutionSize(resolution);
    if (image.cols != size.width || image.rows != size.height) {
      throw ReplyFormatError("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                             ", expected " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                             " (resolution " + std::to_string(resolution) + ")");
    }
    return;
  }
  for (int r = 0; r <= 3; ++r) {
    const ImageSize size = RovioResolutionSize(r);
    if (image.cols == size.width && image.rows == size.height) return;
  }
  throw ReplyFormatError("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         ", not a Rovio resolution");
}

cv::Mat RovioClient::Snapshot() {
  // A changing number against caches, as the robot's own clients do.
  const std::string target = "/Jpeg/CamImg" + std::to_string(1000 + snapshot_counter_++ % 9000) + ".jpg";
  const std::string request = "/Jpeg/CamImg.jpg";
  cv::Mat image;
  Request(target, request, [&](const Reply& reply) {
    if (reply.content_type.rfind("image/jpeg", 0) != 0) {
      throw ReplyFormatError("expected image/jpeg, got \"" + reply.content_type + "\" (" +
                             std::to_string(reply.body.size()) + " bytes)");
    }
    if (!IsJpeg(reply.body)) {
      throw ReplyFormatError("not a complete JPEG (" + std::to_string(reply.body.size()) + " bytes)");
    }
    const cv::Mat bytes(1, static_cast<int>(reply.body.size()), CV_8UC1, const_cast<char*>(reply.body.data()));
    image = cv::imdecode(bytes, cv::IMREAD_COLOR);
    if (image.empty()) throw ReplyFormatError("the JPEG does not decode");
    CheckSize(image);
  });
  ++snapshots_taken_;
  return image;
}

RovioReport RovioClient::GetReport() {
  const std::string request = NavRequestName(1);
  RovioReport report;
  Request("/rev.cgi?Cmd=nav&action=1", request, [&](const Reply& reply) { report = ParseRovioReport(reply.body); });
  if (report.response != kRovioSuccess) {
    throw RovioError(RovioError::Kind::kRobotCode, address(), request,
                     "response " + std::to_string(report.response) + " " + RovioResponseName(report.response));
  }
  resolution_ = report.resolution;
  return report;
}

void RovioClient::ManualDrive(DriveCode drive, int speed, std::optional<int> angle) {
  RequireRange("speed", speed, 1, 10);
  std::string query = "action=18&drive=" + std::to_string(static_cast<int>(drive)) + "&speed=" + std::to_string(speed);
  if (angle) query += "&angle=" + std::to_string(*angle);
  NavCommand(query, NavRequestName(18));
}

void RovioClient::MoveHead(HeadPosition head) {
  const DriveCode code = head == HeadPosition::kDown ? DriveCode::kHeadDown
                         : head == HeadPosition::kUp ? DriveCode::kHeadUp
                                                     : DriveCode::kHeadMiddle;
  int position = -1;
  // No completion signal: wait, then read head_position; a lost command is sent once more.
  for (int command = 1; command <= 2; ++command) {
    NavCommand("action=18&drive=" + std::to_string(static_cast<int>(code)), NavRequestName(18));
    Wait(options_.head_wait_s);
    position = GetReport().head_position;
    if (HeadPositionReached(head, position)) return;
  }
  throw RovioError(RovioError::Kind::kHeadNotMoved, address(), NavRequestName(18),
                   std::string("head ") + HeadPositionName(head) + " not reached: head_position " +
                       std::to_string(position) + " after 2 commands");
}

void RovioClient::Turn20(bool left) {
  ManualDrive(left ? DriveCode::kTurnLeft20 : DriveCode::kTurnRight20, 5);
  Wait(options_.turn_wait_s);
}

void RovioClient::TurnAngle(bool left, int angle_code) {
  RequireRange("angle", angle_code, 1, 15);
  ManualDrive(left ? DriveCode::kTurnLeft20 : DriveCode::kTurnRight20, 5, angle_code);
  Wait(options_.turn_wait_s * (angle_code + 1) * 11.25 / 20.0);
}

int RovioClient::DriveStraight(double distance_m, int speed) {
  RequireRange("speed", speed, 1, 10);
  if (!std::isfinite(distance_m) || std::abs(distance_m) > 20.0) {
    throw std::invalid_argument("distance " + std::to_string(distance_m) + " m is not within 20 m");
  }
  // Speed 1 is the fastest; a pulse's length falls linearly to a tenth at speed 10.
  const double pulse_m = options_.pulse_m_at_speed_1 * (11 - speed) / 10.0;
  const int pulses = static_cast<int>(std::lround(std::abs(distance_m) / pulse_m));
  const DriveCode code = distance_m >= 0 ? DriveCode::kForward : DriveCode::kBackward;
  try {
    for (int i = 0; i < pulses; ++i) {
      ManualDrive(code, speed);
      Wait(options_.pulse_interval_s);
    }
  } catch (const RovioError&) {
    try {
      Stop();
    } catch (const RovioError&) {
      // The first failure is the one to report.
    }
    throw;
  }
  Stop();
  return pulses;
}

void RovioClient::Stop() { NavCommand("action=33", NavRequestName(33)); }

void RovioClient::ResetNav() { NavCommand("action=17", NavRequestName(17)); }

void RovioClient::SetResolution(int res_type) {
  RequireRange("resolution", res_type, 0, 3);
  Request("/ChangeResolution.cgi?ResType=" + std::to_string(res_type), "/ChangeResolution.cgi", [](const Reply&) {});
  resolution_ = res_type;
}

void RovioClient::SetBrightness(int brightness) {
  RequireRange("brightness", brightness, 0, 6);
  Request("/ChangeBrightness.cgi?Brightness=" + std::to_string(brightness), "/ChangeBrightness.cgi",
          [](const Reply&) {});
}

void RovioClient::SetCompression(int ratio) {
  RequireRange("compression ratio", ratio, 0, 2);
  Request("/ChangeCompressRatio.cgi?Ratio=" + std::to_string(ratio), "/ChangeCompressRatio.cgi", [](const Reply&) {});
}

void RovioClient::SetHeadlight(bool on) { NavCommand(std::string("action=19&LIGHT=") + (on ? "1" : "0"), NavRequestName(19)); }

}  // namespace rovio
