// The Rovio client (robot/rovio_client.h) against the simulated Rovio
// (robot/sim_rovio.h) and against tiny misbehaving servers, all on 127.0.0.1
// with ephemeral ports. Every wait is bounded.

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "core/json_fields.h"
#include "tests/command_line_util.h"
#include "datasets/renderer.h"
#include "datasets/synth.h"
#include "robot/rovio_client.h"
#include "robot/sim_rovio.h"
// After Eigen: <httplib.h> brings <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace rovio {
namespace {

namespace fs = std::filesystem;

// Short waits: the simulator's head and the client's wait for it are sped up alike.
SimRovioOptions FastSim(const std::string& world = "range") {
  SimRovioOptions o;
  o.world = world;
  o.motion.head_travel_s = 0.2;
  o.motion.turn_error_deg = 1.0;
  return o;
}

RovioClientOptions ClientFor(int port) {
  RovioClientOptions o;
  o.address = {"127.0.0.1", port};
  o.timeout_s = 5.0;
  o.tries = 2;
  o.retry_pause_s = 0.05;
  o.head_wait_s = 0.3;
  o.turn_wait_s = 0.4;
  o.pulse_interval_s = 0.1;
  return o;
}

double DegBetween(double a_rad, double b_rad) { return RadToDeg(std::remainder(a_rad - b_rad, 2 * kPi)); }

// A server for misbehaving robots: one handler for every GET, counting requests.
class FakeRovio {
 public:
  explicit FakeRovio(std::function<void(const httplib::Request&, httplib::Response&)> handler) {
    server_.Get(".*", [this, handler](const httplib::Request& req, httplib::Response& res) {
      ++requests_;
      handler(req, res);
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    // stop() is lost on a server that has not begun to listen: wait (bounded) until it has.
    for (int i = 0; i < 5000 && !server_.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ~FakeRovio() {
    server_.stop();
    thread_.join();
  }
  int port() const { return port_; }
  int requests() const { return requests_; }

 private:
  httplib::Server server_;
  std::thread thread_;
  int port_ = 0;
  std::atomic<int> requests_{0};
};

std::string JpegOf(int width, int height) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(40, 120, 200));
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

template <typename F>
RovioError ExpectRovioError(F&& action) {
  try {
    action();
  } catch (const RovioError& e) {
    return e;
  }
  ADD_FAILURE() << "no RovioError";
  return RovioError(RovioError::Kind::kConnection, "", "", "");
}

TEST(RovioClient, ParsesAddresses) {
  EXPECT_EQ(ParseRovioAddress("192.168.10.18").port, 80);
  EXPECT_EQ(ParseRovioAddress("http://192.168.10.18:8080/").host, "192.168.10.18");
  EXPECT_EQ(ParseRovioAddress("http://192.168.10.18:8080/").port, 8080);
  EXPECT_EQ(ParseRovioAddress("rovio.local:81").host, "rovio.local");
  EXPECT_THROW(ParseRovioAddress("https://rovio"), InputError);
  EXPECT_THROW(ParseRovioAddress("rovio:0"), InputError);
  EXPECT_THROW(ParseRovioAddress("rovio:80x"), InputError);
  EXPECT_THROW(ParseRovioAddress("http://rovio/cgi"), InputError);
  EXPECT_THROW(ParseRovioAddress(""), InputError);
}

TEST(RovioClient, ReportAndCameraSettings) {
  SimRovio sim(FastSim());
  RovioClient client(ClientFor(sim.Start(0)));
  RovioReport r = client.GetReport();
  // At power-on: head down (202-204), the firmware's default resolution 2, no IR.
  EXPECT_GE(r.head_position, 202);
  EXPECT_LE(r.head_position, 204);
  EXPECT_EQ(r.resolution, 2);
  EXPECT_GE(r.battery, 106);
  EXPECT_LE(r.battery, 127);
  EXPECT_EQ(r.flags & 4, 0);
  client.SetBrightness(3);
  client.SetCompression(0);
  client.SetResolution(1);
  client.SetHeadlight(true);
  r = client.GetReport();
  EXPECT_EQ(r.brightness, 3);
  EXPECT_EQ(r.video_compression, 0);
  EXPECT_EQ(r.resolution, 1);
  EXPECT_EQ(r.fields.at("user_check"), "0");
  client.Stop();
  client.ResetNav();
}

TEST(RovioClient, SnapshotsHaveTheResolutionsSize) {
  SimRovio sim(FastSim());
  RovioClient client(ClientFor(sim.Start(0)));
  const int expected[4][2] = {{176, 144}, {320, 240}, {352, 288}, {640, 480}};
  for (int res = 0; res < 4; ++res) {
    client.SetResolution(res);
    const cv::Mat image = client.Snapshot();
    EXPECT_EQ(image.cols, expected[res][0]) << res;
    EXPECT_EQ(image.rows, expected[res][1]) << res;
    EXPECT_EQ(image.type(), CV_8UC3);
  }
  EXPECT_EQ(sim.snapshots(), 4);
}

TEST(RovioClient, HeadCommandsAreConfirmedByHeadPosition) {
  SimRovio sim(FastSim());
  RovioClient client(ClientFor(sim.Start(0)));
  client.MoveHead(HeadPosition::kUp);
  EXPECT_DOUBLE_EQ(sim.TrueHeadPosition(), 65.0);
  client.MoveHead(HeadPosition::kMiddle);
  EXPECT_DOUBLE_EQ(sim.TrueHeadPosition(), 137.0);
  const int middle = client.GetReport().head_position;
  EXPECT_GE(middle, 135);
  EXPECT_LE(middle, 140);
  client.MoveHead(HeadPosition::kDown);
  EXPECT_DOUBLE_EQ(sim.TrueHeadPosition(), 204.0);
}

TEST(RovioClient, TurnsAndStraightDrivesMoveTheRobot) {
  SimRovio sim(FastSim());  // turn error 1 degree
  RovioClient client(ClientFor(sim.Start(0)));
  client.Turn20(true);
  const Pose2D left = sim.TruePose();
  EXPECT_NEAR(RadToDeg(left.yaw_rad), 20.0, 5.0);  // 5 sigma
  client.Turn20(false);
  const Pose2D back = sim.TruePose();
  EXPECT_NEAR(DegBetween(back.yaw_rad, left.yaw_rad), -20.0, 5.0);
  client.TurnAngle(true, 7);  // (7 + 1) * 11.25 = 90 degrees
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));  // bounded: a 90-degree turn takes 1.6 s in all
  const Pose2D turned = sim.TruePose();
  EXPECT_NEAR(DegBetween(turned.yaw_rad, back.yaw_rad), 90.0, 5.0 * std::sqrt(4.5));
  // 0.3 m at speed 1: 10 pulses of 3 cm along the heading (5 % error each).
  EXPECT_EQ(client.DriveStraight(0.3, 1), 10);
  const Pose2D driven = sim.TruePose();
  const double dx = driven.x_m - turned.x_m, dy = driven.y_m - turned.y_m;
  EXPECT_NEAR(std::hypot(dx, dy), 0.3, 0.05);
  EXPECT_NEAR(DegBetween(std::atan2(dy, dx), turned.yaw_rad), 0.0, 1.0);
  // Backwards.
  client.DriveStraight(-0.09, 1);
  const Pose2D reversed = sim.TruePose();
  EXPECT_NEAR(std::hypot(reversed.x_m - turned.x_m, reversed.y_m - turned.y_m), 0.21, 0.05);
  EXPECT_THROW(client.DriveStraight(0.1, 0), std::invalid_argument);
  EXPECT_THROW(client.TurnAngle(true, 16), std::invalid_argument);
}

TEST(RovioClient, UserCheckingNeedsTheCredentials) {
  SimRovioOptions o = FastSim();
  o.user = "admin";
  o.password = "s3cret-pw";
  SimRovio sim(o);
  const int port = sim.Start(0);
  // A bare HTTP request is refused with 401 and a Basic challenge.
  httplib::Client raw("127.0.0.1", port);
  const httplib::Result bare = raw.Get("/rev.cgi?Cmd=nav&action=1");
  ASSERT_TRUE(bare);
  EXPECT_EQ(bare->status, 401);
  EXPECT_EQ(bare->get_header_value("WWW-Authenticate").rfind("Basic", 0), 0u);

  RovioClientOptions c = ClientFor(port);
  const RovioError none = ExpectRovioError([&] { RovioClient(c).GetReport(); });
  EXPECT_EQ(none.kind(), RovioError::Kind::kUnauthorized);
  EXPECT_EQ(std::string(none.what()), "rovio at 127.0.0.1:" + std::to_string(port) +
                                          ": /rev.cgi action 1: HTTP 401: user checking is on; give a user and password");
  c.user = "admin";
  c.password = "wrong-pw";
  const RovioError wrong = ExpectRovioError([&] { RovioClient(c).Snapshot(); });
  EXPECT_EQ(wrong.kind(), RovioError::Kind::kUnauthorized);
  EXPECT_EQ(std::string(wrong.what()).find("wrong-pw"), std::string::npos);
  EXPECT_NE(std::string(wrong.what()).find("the user or password is wrong"), std::string::npos);
  c.password = "s3cret-pw";
  RovioClient good(c);
  EXPECT_EQ(good.GetReport().fields.at("user_check"), "1");
  EXPECT_EQ(good.Snapshot().cols, 352);
}

TEST(RovioClient, LostCommandsAreAcknowledgedAndNotDone) {
  SimRovioOptions o = FastSim();
  o.loss = 1.0;
  SimRovio sim(o);
  const int port = sim.Start(0);
  RovioClient client(ClientFor(port));
  client.Turn20(true);  // the robot says SUCCESS ...
  EXPECT_DOUBLE_EQ(sim.TruePose().yaw_rad, 0.0);  // ... and did nothing
  // A lost head command is sent once more, then reported.
  const RovioError e = ExpectRovioError([&] { client.MoveHead(HeadPosition::kUp); });
  EXPECT_EQ(e.kind(), RovioError::Kind::kHeadNotMoved);
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("rovio at 127.0.0.1:" + std::to_string(port) + ": /rev.cgi action 18: head up not reached: head_position 20", 0), 0u) << what;
  EXPECT_NE(what.find(" after 2 commands"), std::string::npos);
}

TEST(RovioClient, SomeCommandsAreLost) {
  SimRovioOptions o = FastSim();
  o.loss = 0.5;
  o.seed = 11;
  o.motion.turn_rate_deg_s = 400.0;  // quick turns: 20 of them in a few seconds
  SimRovio sim(o);
  RovioClientOptions c = ClientFor(sim.Start(0));
  c.turn_wait_s = 0.1;
  RovioClient client(c);
  int lost = 0;
  for (int i = 0; i < 20; ++i) {
    const double before = sim.TruePose().yaw_rad;
    client.Turn20(true);
    const double turned = DegBetween(sim.TruePose().yaw_rad, before);
    EXPECT_TRUE(std::abs(turned) < 1e-9 || std::abs(turned - 20.0) < 5.0) << turned;
    if (std::abs(turned) < 1e-9) ++lost;
  }
  // Binomial(20, 0.5): 3..17 lost with probability > 0.997.
  EXPECT_GE(lost, 3);
  EXPECT_LE(lost, 17);
}

TEST(RovioClient, LatencyBeyondTheTimeoutIsATimeout) {
  SimRovioOptions o = FastSim();
  o.latency_ms = 700;
  SimRovio sim(o);
  const int port = sim.Start(0);
  RovioClientOptions c = ClientFor(port);
  c.timeout_s = 3.0;
  EXPECT_EQ(RovioClient(c).GetReport().response, 0);  // slow but in time
  c.timeout_s = 0.25;
  const RovioError e = ExpectRovioError([&] { RovioClient(c).GetReport(); });
  EXPECT_EQ(e.kind(), RovioError::Kind::kTimeout);
  EXPECT_EQ(std::string(e.what()),
            "rovio at 127.0.0.1:" + std::to_string(port) + ": /rev.cgi action 1: timed out after 0.25 s (2 tries)");
}

TEST(RovioClient, AStallingServerTimesOutAfterItsTries) {
  std::mutex mutex;
  std::condition_variable released;
  bool done = false;
  {
    FakeRovio stall([&](const httplib::Request&, httplib::Response& res) {
      std::unique_lock<std::mutex> lock(mutex);
      released.wait_for(lock, std::chrono::seconds(3), [&] { return done; });  // bounded stall
      res.set_content("Cmd = nav\nresponses = 0\n", "text/plain");
    });
    RovioClientOptions c = ClientFor(stall.port());
    c.timeout_s = 0.2;
    c.tries = 3;
    const RovioError e = ExpectRovioError([&] { RovioClient(c).ManualDrive(DriveCode::kTurnRight20, 5); });
    EXPECT_EQ(e.kind(), RovioError::Kind::kTimeout);
    EXPECT_EQ(std::string(e.what()),
              "rovio at 127.0.0.1:" + std::to_string(stall.port()) + ": /rev.cgi action 18: timed out after 0.2 s (3 tries)");
    {
      std::lock_guard<std::mutex> lock(mutex);
      done = true;
    }
    released.notify_all();
    EXPECT_EQ(stall.requests(), 3);
  }
}

TEST(RovioClient, NothingListeningIsAConnectionError) {
  int port = 0;
  { FakeRovio closed([](const httplib::Request&, httplib::Response&) {}); port = closed.port(); }
  RovioClientOptions c = ClientFor(port);
  const RovioError e = ExpectRovioError([&] { RovioClient(c).GetReport(); });
  EXPECT_EQ(e.kind(), RovioError::Kind::kConnection);
  EXPECT_EQ(std::string(e.what()).rfind("rovio at 127.0.0.1:" + std::to_string(port) + ": /rev.cgi action 1: ", 0), 0u);
  EXPECT_NE(std::string(e.what()).find("(2 tries)"), std::string::npos);
}

TEST(RovioClient, MalformedRepliesAreRetriedThenReported) {
  const std::string jpeg = JpegOf(352, 288);
  std::string mode;
  FakeRovio fake([&](const httplib::Request& req, httplib::Response& res) {
    if (mode == "html") res.set_content("<html><body>Error 500</body></html>", "text/html");
    if (mode == "truncated") res.set_content(jpeg.substr(0, jpeg.size() / 2), "image/jpeg");
    if (mode == "wrong size") res.set_content(JpegOf(100, 100), "image/jpeg");
    if (mode == "not jpeg") res.set_content("\xFF\xD8 garbage \xFF\xD9", "image/jpeg");
    if (mode == "status") res.status = 500;
    if (mode == "report") res.set_content("Cmd = nav\nresponses = 0|x=1|y=2|theta=0.5|battery=120\n", "text/plain");
    if (mode == "busy") res.set_content("Cmd = nav\nresponses = 2\n", "text/plain");
    if (mode == "good") res.set_content(jpeg, "image/jpeg");
    (void)req;
  });
  RovioClientOptions c = ClientFor(fake.port());
  c.tries = 3;
  RovioClient client(c);
  const std::string prefix = "rovio at 127.0.0.1:" + std::to_string(fake.port()) + ": ";
  const auto failure = [&](const std::string& m, const std::function<void()>& action) {
    mode = m;
    const int before = fake.requests();
    const RovioError e = ExpectRovioError(action);
    EXPECT_EQ(fake.requests() - before, m == "busy" ? 1 : 3) << m;  // a robot's answer is not retried
    return std::string(e.what());
  };
  const auto snapshot = [&] { client.Snapshot(); };
  const auto report = [&] { client.GetReport(); };
  EXPECT_EQ(failure("html", snapshot),
            prefix + "/Jpeg/CamImg.jpg: bad reply: expected image/jpeg, got \"text/html\" (35 bytes) (3 tries)");
  EXPECT_EQ(failure("truncated", snapshot),
            prefix + "/Jpeg/CamImg.jpg: bad reply: not a complete JPEG (" + std::to_string(jpeg.size() / 2) +
                " bytes) (3 tries)");
  EXPECT_EQ(failure("wrong size", snapshot),
            prefix + "/Jpeg/CamImg.jpg: bad reply: image is 100x100, not a Rovio resolution (3 tries)");
  EXPECT_EQ(failure("not jpeg", snapshot), prefix + "/Jpeg/CamImg.jpg: bad reply: the JPEG does not decode (3 tries)");
  EXPECT_EQ(failure("status", report), prefix + "/rev.cgi action 1: HTTP status 500 (3 tries)");
  EXPECT_EQ(failure("html", report),
            prefix + "/rev.cgi action 1: bad reply: not a navigation reply (starts with \"<html><body>Error 500</body></html>\") (3 tries)");
  EXPECT_EQ(failure("report", report), prefix + "/rev.cgi action 1: bad reply: head_position: missing (3 tries)");
  EXPECT_EQ(failure("busy", [&] { client.Turn20(true); }), prefix + "/rev.cgi action 18: response 2 ROBOT_BUSY");
  mode = "good";
  EXPECT_EQ(client.Snapshot().cols, 352);
}

TEST(RovioClient, ABadReplyThenAGoodOneIsRetriedTransparently) {
  const std::string jpeg = JpegOf(640, 480);
  std::atomic<int> calls{0};
  FakeRovio flaky([&](const httplib::Request&, httplib::Response& res) {
    if (calls++ == 0) res.set_content(jpeg.substr(0, 1000), "image/jpeg");
    else res.set_content(jpeg, "image/jpeg");
  });
  RovioClient client(ClientFor(flaky.port()));
  EXPECT_EQ(client.Snapshot().cols, 640);
  EXPECT_EQ(flaky.requests(), 2);
}

// The simulator's snapshot at a placed pose is what the renderer gives for that
// pose (the truth log supplies the light and noise seed, the test the pose).
TEST(SimRovio, SnapshotIsTheRenderAtThePlacedPose) {
  const ScopedTestFolder dir("sim_truth");
  SimRovioOptions o = FastSim("lab");
  o.seed = 5;
  o.truth_log = (dir.path() / "truth.jsonl").string();
  SimRovio sim(o);
  const int port = sim.Start(0);
  RovioClient client(ClientFor(port));
  client.SetResolution(3);
  httplib::Client raw("127.0.0.1", port);
  const httplib::Result placed =
      raw.Post("/sim/place", httplib::Params{{"x_m", "0.5"}, {"y_m", "-0.2"}, {"yaw_deg", "30"}, {"head", "up"}});
  ASSERT_TRUE(placed);
  ASSERT_EQ(placed->status, 200);
  const cv::Mat snapshot = client.Snapshot();

  std::ifstream log(o.truth_log);
  std::string line;
  ASSERT_TRUE(std::getline(log, line));
  const Json truth = Json::parse(line);
  EXPECT_DOUBLE_EQ(truth["x_m"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(truth["y_m"].get<double>(), -0.2);
  EXPECT_NEAR(truth["yaw_deg"].get<double>(), 30.0, 1e-12);
  EXPECT_EQ(truth["head_position"].get<double>(), 65.0);
  EXPECT_EQ(truth["jpeg_quality"].get<int>(), 70);
  EXPECT_EQ(truth["width"].get<int>(), 640);

  Scene world = LoadWorld("lab");
  PrepareSceneTextures(world, 5);
  const Renderer renderer(world);
  FrameLight light;
  light.exposure = truth["exposure"].get<double>();
  for (int c = 0; c < 3; ++c) light.tint[c] = truth["tint"][c].get<float>();
  light.direction = Eigen::Vector3d(truth["light_direction"][0].get<double>(), truth["light_direction"][1].get<double>(),
                                    truth["light_direction"][2].get<double>());
  RenderOptions render;
  render.column_truth = false;
  const auto jpeg_at = [&](const Pose2D& pose) {
    const RenderedFrame frame = renderer.Render(LoadRobot("rovio-a"), Head::kUp, pose, light, render,
                                                truth["noise_seed"].get<uint64_t>());
    std::vector<uchar> bytes;
    cv::imencode(".jpg", frame.image, bytes, {cv::IMWRITE_JPEG_QUALITY, 70});
    return cv::imdecode(bytes, cv::IMREAD_COLOR);
  };
  const cv::Mat expected = jpeg_at(Pose2D{0.5, -0.2, DegToRad(30.0)});
  ASSERT_EQ(expected.size(), snapshot.size());
  EXPECT_EQ(cv::norm(expected, snapshot, cv::NORM_INF), 0.0);
  // A pose one degree off is another picture: the comparison can fail.
  EXPECT_GT(cv::norm(jpeg_at(Pose2D{0.5, -0.2, DegToRad(31.0)}), snapshot, cv::NORM_L1) / snapshot.total(), 3.0);
}

TEST(SimRovio, HoldsTheChessboardPanelInView) {
  SimRovio sim(FastSim("lab"));
  const int port = sim.Start(0);
  RovioClient client(ClientFor(port));
  client.SetResolution(3);
  httplib::Client raw("127.0.0.1", port);
  ASSERT_EQ(raw.Post("/sim/place", httplib::Params{{"x_m", "0"}, {"y_m", "0"}, {"yaw_deg", "0"}, {"head", "up"}})->status, 200);
  // 0.45 m in front of the up head, at its height, upright and facing it.
  const HeadPose up = sim.robot().up;
  const httplib::Result held = raw.Post(
      "/sim/board", httplib::Params{{"x_m", std::to_string(up.forward_m + 0.45)}, {"y_m", "0"},
                                    {"z_m", std::to_string(up.height_m - 0.45 * std::tan(DegToRad(up.pitch_deg)))},
                                    {"yaw_deg", "0"}, {"pitch_deg", "0"}, {"roll_deg", "10"}});
  ASSERT_TRUE(held);
  ASSERT_EQ(held->status, 200) << held->body;
  cv::Mat grey;
  cv::cvtColor(client.Snapshot(), grey, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> corners;
  EXPECT_TRUE(cv::findChessboardCorners(grey, cv::Size(9, 6), corners));
  ASSERT_EQ(raw.Post("/sim/board", httplib::Params{{"remove", "1"}})->status, 200);
  cv::cvtColor(client.Snapshot(), grey, cv::COLOR_BGR2GRAY);
  EXPECT_FALSE(cv::findChessboardCorners(grey, cv::Size(9, 6), corners));
}

}  // namespace
}  // namespace rovio
