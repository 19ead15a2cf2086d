#include "robot/sim_rovio.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <opencv2/imgcodecs.hpp>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <iostream>
#include <optional>
#include <regex>

#include "core/error.h"
#include "core/input_limits.h"
#include "core/json_fields.h"
#include "datasets/synth.h"
#include "robot/rovio_report.h"

namespace rovio {

// What one snapshot rendered, for the truth log.
struct SimRovio::Snapshot {
  int index = 0;
  double t_s = 0.0;
  Pose2D pose;
  double head_position = 0.0;
  int width = 0;
  int height = 0;
  int jpeg_quality = 0;
  FrameLight light;
  uint64_t noise_seed = 0;
  bool board = false;
};

struct SimRovio::Route {
  std::string method;
  std::string pattern;
  std::regex regex;
  std::function<void(const httplib::Request&, httplib::Response&)> handler;
};

namespace {

// ChangeCompressRatio's Ratio 0..2 as JPEG quality; 2 is `rovio synth`'s default 70.
constexpr int kJpegQuality[3] = {40, 55, 70};

std::optional<int> ParseInt(const std::string& text) {
  int value = 0;
  const auto [ptr, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<double> ParseReal(const std::string& text) {
  double value = 0.0;
  const auto [ptr, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// A parameter of the query string or of a form body (the robot's web UI POSTs its commands).
std::optional<std::string> Param(const httplib::Request& req, const std::string& key) {
  if (req.has_param(key)) return req.get_param_value(key);
  httplib::Params body;
  httplib::detail::parse_query_text(req.body, body);
  const auto it = body.find(key);
  if (it != body.end()) return it->second;
  return std::nullopt;
}

std::string NavReply(int code) { return "Cmd = nav\nresponses = " + std::to_string(code) + "\n"; }

void NoCache(httplib::Response& res) {
  res.set_header("Pragma", "no-cache");
  res.set_header("Cache-Control", "no-cache");
  res.set_header("Expires", "01 Jan 1970 00:00:00 GMT");
}

void BadRequest(httplib::Response& res, const std::string& problem) {
  res.status = 400;
  res.set_content(problem + "\n", "text/plain");
}

double Gaussian(std::mt19937_64& rng, double sigma) { return std::normal_distribution<double>(0.0, sigma)(rng); }

// One connection's socket as httplib reads it, bounded (core/input_limits.h):
// a request (request line, headers and body) may take at most
// kMaxSimRequestSeconds and kMaxSimRequestBytes, and the read timeout holds
// between two bytes; a stopping server ends every wait within 50 ms. httplib's
// own stream has only the per-read timeout, so a client sending one byte a
// second would hold a worker for ever.
class BoundedStream : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;
  BoundedStream(int sock, const std::atomic<int>& listener, double read_timeout_s, double write_timeout_s)
      : sock_(sock), listener_(listener), read_timeout_s_(read_timeout_s), write_timeout_s_(write_timeout_s) {}

  // Waits (up to `seconds`) for the first byte of the next request and starts its budget.
  bool NextRequest(double seconds) {
    if (pos_ == end_ && !WaitFor(POLLIN, Clock::now() + Seconds(seconds))) return false;
    request_start_ = Clock::now();
    request_bytes_ = 0;
    return true;
  }

  bool is_readable() const override { return pos_ < end_ || WaitFor(POLLIN, Clock::now() + Seconds(read_timeout_s_)); }
  bool is_writable() const override { return WaitFor(POLLOUT, Clock::now() + Seconds(write_timeout_s_)); }

  ssize_t read(char* ptr, size_t size) override {
    if (pos_ == end_) {
      if (request_bytes_ >= kMaxSimRequestBytes) return -1;  // cut: the request is too long
      const Clock::time_point deadline =
          std::min(Clock::now() + Seconds(read_timeout_s_), request_start_ + Seconds(kMaxSimRequestSeconds));
      if (!WaitFor(POLLIN, deadline)) return -1;  // cut: too slow
      const ssize_t n = ::recv(sock_, buffer_, std::min(sizeof buffer_, kMaxSimRequestBytes - request_bytes_), 0);
      if (n <= 0) return n;
      request_bytes_ += static_cast<size_t>(n);
      pos_ = 0;
      end_ = static_cast<size_t>(n);
    }
    const size_t n = std::min(size, end_ - pos_);
    std::memcpy(ptr, buffer_ + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    return ::send(sock_, ptr, size, MSG_NOSIGNAL);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { Address(true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { Address(false, ip, port); }
  socket_t socket() const override { return sock_; }

 private:
  static Clock::duration Seconds(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }

  // Polls in 50 ms slices until `events`, the deadline, an error or the server's stop.
  bool WaitFor(short events, Clock::time_point deadline) const {
    while (listener_.load() != INVALID_SOCKET) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return false;
      pollfd fd{sock_, events, 0};
      const int ready = ::poll(&fd, 1, static_cast<int>(std::min<long long>(left, 50)));
      if (ready > 0) return (fd.revents & (events | POLLHUP | POLLERR)) != 0;
      if (ready < 0 && errno != EINTR) return false;
    }
    return false;
  }

  void Address(bool remote, std::string& ip, int& port) const {
    sockaddr_storage addr{};
    socklen_t length = sizeof(addr);
    const int ok = remote ? ::getpeername(sock_, reinterpret_cast<sockaddr*>(&addr), &length)
                          : ::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &length);
    if (ok != 0 || addr.ss_family != AF_INET) return;
    const auto* in = reinterpret_cast<const sockaddr_in*>(&addr);
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &in->sin_addr, text, sizeof(text));
    ip = text;
    port = ntohs(in->sin_port);
  }

  int sock_;
  const std::atomic<int>& listener_;
  double read_timeout_s_, write_timeout_s_;
  char buffer_[4096];
  size_t pos_ = 0, end_ = 0;
  Clock::time_point request_start_ = Clock::now();
  size_t request_bytes_ = 0;
};

// httplib's server with its connections read through BoundedStream (the rest,
// parsing, routing and replies, is httplib's own).
class BoundedServer : public httplib::Server {
 public:
  // httplib listens with a backlog of 5: a burst of connections then waits for SYN
  // retransmits (1 s, 3 s). Linux takes a new backlog from a second listen().
  void WidenBacklog() { ::listen(svr_sock_, 256); }

 private:
  bool process_and_close_socket(socket_t sock) override {
    bool ok = false;
    {
      BoundedStream stream(sock, svr_sock_, read_timeout_sec_ + read_timeout_usec_ * 1e-6,
                           write_timeout_sec_ + write_timeout_usec_ * 1e-6);
      for (size_t left = keep_alive_max_count_; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
        if (!stream.NextRequest(static_cast<double>(keep_alive_timeout_sec_))) break;
        bool closed = false;
        ok = process_request(stream, left == 1, closed, nullptr);
        if (!ok || closed) break;
      }
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return ok;
  }
};

}  // namespace

HeadPose SimHeadPose(const RobotParams& robot, double head_position) {
  if (head_position >= kHeadPositionDown) return robot.down;
  if (head_position <= kHeadPositionUp) return robot.up;
  const double f = (kHeadPositionDown - head_position) / (kHeadPositionDown - kHeadPositionUp);
  const auto mix = [f](double a, double b) { return a + f * (b - a); };
  const HeadPose& a = robot.down;
  const HeadPose& b = robot.up;
  return {mix(a.height_m, b.height_m), mix(a.pitch_deg, b.pitch_deg), mix(a.forward_m, b.forward_m),
          mix(a.lateral_m, b.lateral_m), mix(a.yaw_deg, b.yaw_deg), mix(a.roll_deg, b.roll_deg)};
}

RobotParams SimCameraAt(const RobotParams& robot, int width, int height) {
  if (width == robot.width && height == robot.height) return robot;
  RobotParams scaled = robot;
  const double sx = double(width) / robot.width, sy = double(height) / robot.height;
  scaled.width = width;
  scaled.height = height;
  scaled.camera.fx *= sx;
  scaled.camera.fy *= sy;
  // Pixel centres are at integers: scale about the image's corner at (-0.5, -0.5).
  scaled.camera.cx = (robot.camera.cx + 0.5) * sx - 0.5;
  scaled.camera.cy = (robot.camera.cy + 0.5) * sy - 0.5;
  return scaled;
}

SimRovio::SimRovio(SimRovioOptions options)
    : options_(std::move(options)),
      robot_(LoadRobot(options_.robot)),
      world_(LoadWorld(options_.world)),
      server_(std::make_unique<BoundedServer>()),  // requests bounded in bytes and time (core/input_limits.h)
      motion_(&world_, options_.motion, options_.seed * 0x9E3779B97F4A7C15ull + 1),
      rng_(options_.seed * 0x9E3779B97F4A7C15ull + 2),
      light_rng_(options_.seed * 0x9E3779B97F4A7C15ull + 3),
      resolution_(options_.resolution) {
  if (options_.loss < 0.0 || options_.loss > 1.0) {
    throw InputError("", "--loss", "value " + std::to_string(options_.loss) + " is outside [0, 1]");
  }
  if (options_.latency_ms < 0 || options_.latency_ms > 60000) {
    throw InputError("", "--latency-ms", "value " + std::to_string(options_.latency_ms) + " is outside [0, 60000]");
  }
  if (options_.user.empty() != options_.password.empty()) {
    throw InputError("", "--user", "give both --user and --password, or neither");
  }
  if (resolution_ < 0 || resolution_ > 3) throw InputError("", "resolution", "outside [0, 3]");
  PrepareSceneTextures(world_, options_.seed);
  renderer_ = std::make_shared<const Renderer>(world_);
  if (!options_.user.empty()) {
    expected_authorization_ = httplib::make_basic_authentication_header(options_.user, options_.password).second;
  }
  if (!options_.truth_log.empty()) {
    truth_log_.open(options_.truth_log, std::ios::out | std::ios::trunc);
    if (!truth_log_) throw InputError(options_.truth_log, "--truth-log", "cannot open for writing");
  }
  // Starts like a Rovio at power-on: at the origin, head down, at rest.
  motion_.Place(0.0, Pose2D{}, kHeadPositionDown);

  httplib::Server& s = *server_;
  // The robot serves 20 connections at a time; the simulator more (core/input_limits.h), each request
  // bounded in bytes and time by BoundedServer, so that clients stuck sending cannot starve the others.
  s.new_task_queue = [] { return new httplib::ThreadPool(kSimServerThreads); };
  s.set_read_timeout(2, 0);
  s.set_write_timeout(2, 0);
  s.set_keep_alive_timeout(1);
  s.set_payload_max_length(64 * 1024);
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    return Refused(req, res) ? httplib::Server::HandlerResponse::Handled : httplib::Server::HandlerResponse::Unhandled;
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
    std::string what = "unknown";
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    res.status = 500;
    res.set_content("internal error: " + what + "\n", "text/plain");
  });
  if (options_.log_requests) {
    // The path only: the Authorization header (the credentials) is never printed.
    s.set_logger([](const httplib::Request& req, const httplib::Response& res) {
      std::cerr << "sim-server: " << req.method << " " << req.path << " -> " << res.status << "\n";
    });
  }
  const auto nav = [this](const httplib::Request& req, httplib::Response& res) { HandleNav(req, res); };
  routes_.push_back({"GET", "/rev.cgi", {}, nav});
  routes_.push_back({"POST", "/rev.cgi", {}, nav});
  routes_.push_back({"GET", R"(/Jpeg/CamImg[^/]*\.jpg)", {},
                     [this](const httplib::Request&, httplib::Response& res) { HandleSnapshot(res); }});
  routes_.push_back({"GET", "/ChangeResolution.cgi", {}, [this](const httplib::Request& req, httplib::Response& res) {
                       HandleSetting(req, res, "ResType", 0, 3, &SimRovio::resolution_);
                     }});
  routes_.push_back({"GET", "/ChangeCompressRatio.cgi", {}, [this](const httplib::Request& req, httplib::Response& res) {
                       HandleSetting(req, res, "Ratio", 0, 2, &SimRovio::compression_);
                     }});
  routes_.push_back({"GET", "/ChangeBrightness.cgi", {}, [this](const httplib::Request& req, httplib::Response& res) {
                       HandleSetting(req, res, "Brightness", 0, 6, &SimRovio::brightness_);
                     }});
  routes_.push_back({"GET", "/ChangeFramerate.cgi", {}, [this](const httplib::Request& req, httplib::Response& res) {
                       HandleSetting(req, res, "Framerate", 2, 32, &SimRovio::frame_rate_);
                     }});
  routes_.push_back({"POST", "/sim/place", {},
                     [this](const httplib::Request& req, httplib::Response& res) { HandlePlace(req, res); }});
  routes_.push_back({"POST", "/sim/board", {},
                     [this](const httplib::Request& req, httplib::Response& res) { HandleBoard(req, res); }});
  for (Route& r : routes_) {
    r.regex = std::regex(r.pattern);
    if (r.method == "GET") s.Get(r.pattern, r.handler);
    else s.Post(r.pattern, r.handler);
  }
}

SimRovio::Reply SimRovio::Respond(const std::string& method, const std::string& target, const std::string& body,
                                  const std::string& authorization) {
  // As httplib's server reads a request line (its limits, the server's payload limit of 64 KiB): the
  // path URL-decoded, the query parsed.
  if (target.size() >= CPPHTTPLIB_REQUEST_URI_MAX_LENGTH) return {414, "", ""};
  if (body.size() > 64 * 1024) return {413, "", ""};
  httplib::Request req;
  req.method = method;
  req.target = target;
  const size_t query = target.find('?');
  req.path = httplib::detail::decode_url(target.substr(0, query), false);
  if (query != std::string::npos) httplib::detail::parse_query_text(target.substr(query + 1), req.params);
  req.body = body;
  if (!authorization.empty()) req.headers.emplace("Authorization", authorization);
  httplib::Response res;
  if (!Refused(req, res)) {
    const auto it = std::find_if(routes_.begin(), routes_.end(), [&](const Route& r) {
      return r.method == (method == "HEAD" ? "GET" : method) && std::regex_match(req.path, r.regex);
    });
    if (it == routes_.end()) {
      res.status = 404;
    } else {
      it->handler(req, res);
    }
  }
  return {res.status == -1 ? 200 : res.status, res.get_header_value("Content-Type"), res.body};
}

SimRovio::~SimRovio() { Stop(); }

int SimRovio::Start(int port) {
  if (thread_.joinable()) throw std::logic_error("SimRovio::Start called twice");
  // 127.0.0.1 only: the simulator is never reachable from another host.
  int bound = port;
  if (port == 0) {
    bound = server_->bind_to_any_port("127.0.0.1");
  } else if (!server_->bind_to_port("127.0.0.1", port)) {
    bound = -1;
  }
  if (bound <= 0) throw InputError("", "--port", "cannot listen on 127.0.0.1:" + std::to_string(port));
  static_cast<BoundedServer&>(*server_).WidenBacklog();
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // httplib's stop() is lost on a server that has not begun to listen: wait (bounded) until it has.
  for (int i = 0; i < 5000 && !server_->is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return bound;
}

void SimRovio::Stop() {
  if (!thread_.joinable()) return;
  server_->stop();
  thread_.join();
}

double SimRovio::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

Pose2D SimRovio::TruePose() {
  std::lock_guard<std::mutex> lock(mutex_);
  return motion_.PoseAt(Now());
}

double SimRovio::TrueHeadPosition() {
  std::lock_guard<std::mutex> lock(mutex_);
  return motion_.HeadPositionAt(Now());
}

int SimRovio::snapshots() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return snapshot_count_;
}

bool SimRovio::Authorized(const httplib::Request& req) const {
  if (expected_authorization_.empty()) return true;
  return req.get_header_value("Authorization") == expected_authorization_;
}

bool SimRovio::Refused(const httplib::Request& req, httplib::Response& res) const {
  if (options_.latency_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(options_.latency_ms));
  if (Authorized(req)) return false;
  res.status = 401;
  res.set_header("WWW-Authenticate", "Basic realm=\"Rovio\"");
  res.set_content("401 Unauthorized\n", "text/plain");
  return true;
}

void SimRovio::HandleNav(const httplib::Request& req, httplib::Response& res) {
  NoCache(res);
  const std::optional<std::string> cmd = Param(req, "Cmd");
  if (!cmd || *cmd != "nav") return BadRequest(res, "rev.cgi: Cmd: expected \"nav\"");
  const std::optional<std::string> action_text = Param(req, "action");
  std::string body;
  const double t = Now();
  if (!action_text) {
    body = NavReply(kRovioNoParameter);
  } else if (const std::optional<int> action = ParseInt(*action_text); !action) {
    body = NavReply(kRovioParameterOutOfRange);
  } else {
    std::lock_guard<std::mutex> lock(mutex_);
    switch (*action) {
      case 1: body = ReportText(t); break;
      case 17:
      case 33: motion_.Stop(t); body = NavReply(kRovioSuccess); break;
      case 18: body = ManualDrive(req, t); break;
      case 19: {
        const std::optional<std::string> light = Param(req, "LIGHT"), ir = Param(req, "IR");
        const auto flag = [](const std::optional<std::string>& v) { return !v || *v == "0" || *v == "1"; };
        if (!flag(light) || !flag(ir)) {
          body = NavReply(kRovioParameterOutOfRange);
          break;
        }
        if (light) headlight_ = *light == "1";
        if (ir) ir_ = *ir == "1";
        body = NavReply(kRovioSuccess);
        break;
      }
      case 22: body = "Cmd = nav\nresponses = 0|state=0\n"; break;
      default:
        // Paths, docking, stored parameters and the MCU report exist on the robot, not here.
        const bool robot_has_it = (*action >= 2 && *action <= 16) || *action == 20 || *action == 21 ||
                                  (*action >= 23 && *action <= 27);
        body = NavReply(robot_has_it ? kRovioNotImplemented : kRovioUnknownAction);
    }
  }
  res.set_content(body, "text/plain");
}

std::string SimRovio::ManualDrive(const httplib::Request& req, double t) {
  const std::optional<std::string> drive_text = Param(req, "drive");
  if (!drive_text) return NavReply(kRovioNoParameter);
  std::optional<int> drive = ParseInt(*drive_text), speed, angle;
  if (!drive) return NavReply(kRovioParameterOutOfRange);
  if (const auto text = Param(req, "speed")) {
    if (!(speed = ParseInt(*text))) return NavReply(kRovioParameterOutOfRange);
  }
  if (const auto text = Param(req, "angle")) {
    if (!(angle = ParseInt(*text))) return NavReply(kRovioParameterOutOfRange);
  }
  // A lost command: the robot acknowledges it and does nothing, as the papers saw.
  const bool stopping = *drive == 0;
  if (!stopping && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < options_.loss) {
    return NavReply(kRovioSuccess);
  }
  return NavReply(motion_.Drive(t, *drive, speed, angle));
}

std::string SimRovio::ReportText(double t) {
  const Pose2D pose = motion_.PoseAt(t);
  const bool moving = motion_.Moving(t);
  double head = motion_.HeadPositionAt(t);
  // The low stop reads 202-204 on real robots.
  if (head >= kHeadPositionDown) head -= std::uniform_int_distribution<int>(0, 2)(rng_);
  // Without a NorthStar beacon the position fields are noise around nothing useful.
  const int x = std::clamp(static_cast<int>(std::lround(pose.x_m * 1000 + Gaussian(rng_, 2000))), -32767, 32768);
  const int y = std::clamp(static_cast<int>(std::lround(pose.y_m * 1000 + Gaussian(rng_, 2000))), -32767, 32768);
  const double theta = std::remainder(pose.yaw_rad + Gaussian(rng_, 0.5), 2 * kPi);
  // Slowly falling, sagging under motor load, a count of noise.
  const int battery = std::clamp(
      static_cast<int>(std::lround(122 - t / 120.0 - (moving ? 3 : 0))) + std::uniform_int_distribution<int>(-1, 1)(rng_),
      100, 127);
  int flags = 0;
  if (ir_) flags |= 4;
  if (ir_ && motion_.Blocked()) flags |= 2;
  char text[768];
  std::snprintf(text, sizeof(text),
                "Cmd = nav\nresponses = 0|x=%d|y=%d|theta=%.3f|room=0|ss=%d\n"
                "|beacon=0|beacon_x=0|next_room=-1|next_room_ss=0\n"
                "|state=0|ui_status=0|resistance=0|sm=15|pp=0|flags=%04X\n"
                "|brightness=%d|resolution=%d|video_compression=%d|frame_rate=%d\n"
                "|privilege=0|user_check=%d|speaker_volume=15|mic_volume=16\n"
                "|wifi_ss=200|show_time=0|ddns_state=0|email_state=0\n"
                "|battery=%d|charging=0|head_position=%d|ac_freq=0\n",
                x, y, theta, std::uniform_int_distribution<int>(0, 3000)(rng_), flags, brightness_, resolution_,
                compression_, frame_rate_, expected_authorization_.empty() ? 0 : 1, battery,
                static_cast<int>(std::lround(head)));
  return text;
}

void SimRovio::HandleSnapshot(httplib::Response& res) {
  NoCache(res);
  Snapshot shot;
  std::shared_ptr<const Renderer> renderer;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    shot.index = snapshot_count_++;
    shot.t_s = Now();
    shot.pose = motion_.PoseAt(shot.t_s);
    // Integer head positions, as GetReport gives them (and a bounded set of cameras to trace).
    shot.head_position = std::round(motion_.HeadPositionAt(shot.t_s));
    const ImageSize size = RovioResolutionSize(resolution_);
    shot.width = size.width;
    shot.height = size.height;
    shot.jpeg_quality = kJpegQuality[compression_];
    shot.light = SampleFrameLight(world_.lighting, light_rng_, 0.5);  // the scan set's spread
    shot.light.exposure *= (4 + brightness_) / 10.0;  // brightness 6 (the default) leaves it
    shot.noise_seed = options_.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(shot.index) + 1;
    shot.board = renderer_.get() != nullptr && renderer_->scene().shapes.size() != world_.shapes.size();
    renderer = renderer_;
  }
  RobotParams camera = SimCameraAt(robot_, shot.width, shot.height);
  camera.down = SimHeadPose(robot_, shot.head_position);
  RenderOptions render;
  render.column_truth = false;
  const RenderedFrame frame = renderer->Render(camera, Head::kDown, shot.pose, shot.light, render, shot.noise_seed);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", frame.image, jpeg, {cv::IMWRITE_JPEG_QUALITY, shot.jpeg_quality});
  LogTruth(shot);
  res.set_content(std::string(jpeg.begin(), jpeg.end()), "image/jpeg");
}

void SimRovio::LogTruth(const Snapshot& shot) {
  if (!truth_log_.is_open()) return;
  const Json line = {{"snapshot", shot.index},
                     {"t_s", shot.t_s},
                     {"x_m", shot.pose.x_m},
                     {"y_m", shot.pose.y_m},
                     {"yaw_deg", RadToDeg(shot.pose.yaw_rad)},
                     {"head_position", shot.head_position},
                     {"width", shot.width},
                     {"height", shot.height},
                     {"jpeg_quality", shot.jpeg_quality},
                     {"noise_seed", shot.noise_seed},
                     {"exposure", shot.light.exposure},
                     {"tint", {shot.light.tint[0], shot.light.tint[1], shot.light.tint[2]}},
                     {"light_direction", {shot.light.direction.x(), shot.light.direction.y(), shot.light.direction.z()}},
                     {"board", shot.board}};
  std::lock_guard<std::mutex> lock(log_mutex_);
  truth_log_ << line.dump() << '\n' << std::flush;  // whole lines: a reader never sees half of one
}

void SimRovio::HandleSetting(const httplib::Request& req, httplib::Response& res, const std::string& key, int min,
                             int max, int SimRovio::*field) {
  NoCache(res);
  const std::optional<std::string> text = Param(req, key);
  const std::optional<int> value = text ? ParseInt(*text) : std::nullopt;
  if (!value || *value < min || *value > max) {
    return BadRequest(res, req.path + ": " + key + ": expected an integer in [" + std::to_string(min) + ", " +
                               std::to_string(max) + "]");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  this->*field = *value;
  res.set_content("", "text/plain");
}

void SimRovio::HandlePlace(const httplib::Request& req, httplib::Response& res) {
  std::optional<double> values[3];
  const char* keys[3] = {"x_m", "y_m", "yaw_deg"};
  for (int i = 0; i < 3; ++i) {
    const std::optional<std::string> text = Param(req, keys[i]);
    if (!text) return BadRequest(res, std::string("/sim/place: ") + keys[i] + ": missing");
    if (!(values[i] = ParseReal(*text))) return BadRequest(res, std::string("/sim/place: ") + keys[i] + ": not a number");
  }
  double head = kHeadPositionDown;
  if (const std::optional<std::string> text = Param(req, "head")) {
    if (*text == "down") head = kHeadPositionDown;
    else if (*text == "middle") head = kHeadPositionMiddle;
    else if (*text == "up") head = kHeadPositionUp;
    else return BadRequest(res, "/sim/place: head: expected down|middle|up");
  } else {
    std::lock_guard<std::mutex> lock(mutex_);
    head = motion_.HeadPositionAt(Now());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  motion_.Place(Now(), Pose2D{*values[0], *values[1], DegToRad(*values[2])}, head);
  res.set_content("ok\n", "text/plain");
}

void SimRovio::HandleBoard(const httplib::Request& req, httplib::Response& res) {
  if (Param(req, "remove")) {
    auto plain = std::make_shared<const Renderer>(world_);
    std::lock_guard<std::mutex> lock(mutex_);
    renderer_ = plain;
    res.set_content("ok\n", "text/plain");
    return;
  }
  // The panel's centre in the world frame and its orientation: at zero angles it
  // stands upright facing -x (a robot at the origin looks at its front), its
  // columns along -y and its rows downwards; then rolled about x, pitched about y, yawed about z.
  const char* keys[6] = {"x_m", "y_m", "z_m", "yaw_deg", "pitch_deg", "roll_deg"};
  double v[6];
  for (int i = 0; i < 6; ++i) {
    const std::optional<std::string> text = Param(req, keys[i]);
    const std::optional<double> value = text ? ParseReal(*text) : std::nullopt;
    if (!value) return BadRequest(res, std::string("/sim/board: ") + keys[i] + ": missing or not a number");
    v[i] = *value;
  }
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(DegToRad(v[3]), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(DegToRad(v[4]), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(DegToRad(v[5]), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d axis_u = R * -Eigen::Vector3d::UnitY(), axis_v = R * -Eigen::Vector3d::UnitZ();
  const Board board;  // the chessboard set's: 9 x 6 inner corners of 25 mm
  const Eigen::Vector2d size = ChessboardPanelSize(board.cols, board.rows, board.square_m);
  const Eigen::Vector3d centre(v[0], v[1], v[2]);
  const Eigen::Vector3d origin = centre - axis_u * size.x() / 2 - axis_v * size.y() / 2;
  Scene scene = world_;
  Shape panel = ChessboardPanel(board.cols, board.rows, board.square_m, origin, axis_u, axis_v);
  panel.object = scene.AddObject("chessboard", "panel");
  panel.material = scene.FindMaterial("chessboard");
  if (panel.material < 0) return BadRequest(res, "/sim/board: the world has no \"chessboard\" material");
  scene.shapes.push_back(panel);
  auto with_board = std::make_shared<const Renderer>(std::move(scene));
  std::lock_guard<std::mutex> lock(mutex_);
  renderer_ = with_board;
  res.set_content("ok\n", "text/plain");
}

}  // namespace rovio
