// Geometry of the synthetic renderer checked against hand-derived formulas and
// OpenCV's own projection, measured on the rendered pixels.

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "tests/render_test_util.h"

namespace rovio {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

// Subpixel row where column u's profile crosses halfway from the face above to
// the floor below (linear interpolation between pixel centres).
double EdgeRow(const cv::Mat1f& grey, int u) {
  int best = -1;
  float step = 0.0f;
  for (int v = 1; v < grey.rows; ++v) {
    const float d = grey(v - 1, u) - grey(v, u);
    if (d > step) {
      step = d;
      best = v;
    }
  }
  const float face = grey(std::max(0, best - 4), u), floor = grey(std::min(grey.rows - 1, best + 3), u);
  const float half = 0.5f * (face + floor);
  for (int v = std::max(1, best - 3); v < std::min(grey.rows, best + 3); ++v) {
    if (grey(v - 1, u) >= half && grey(v, u) < half) {
      return (v - 1) + (grey(v - 1, u) - half) / (grey(v - 1, u) - grey(v, u));
    }
  }
  return std::nan("");
}

struct FaceCase {
  const char* robot;
  Head head;
  double distance_m;
};

class FaceBaseRowTest : public ::testing::TestWithParam<FaceCase> {};

TEST_P(FaceBaseRowTest, BaseOfFaceSitsOnFlatFloorRow) {
  const FaceCase c = GetParam();
  const RobotParams robot = CleanRobot(c.robot);
  const HeadPose& head = robot.head(c.head);
  Renderer renderer(PlainFaceScene(head.forward_m + c.distance_m, 3.0));
  const RenderedFrame frame = renderer.Render(robot, c.head, Pose2D{}, FrameLight{}, ExactOptions(), 1);
  // Worked by hand: the floor point d ahead and h below the camera is depressed
  // by atan(h / d); the row at depression a is cy + fy * tan(a - pitch).
  const double expected =
      robot.camera.cy + robot.camera.fy * std::tan(std::atan(head.height_m / c.distance_m) - head.pitch_deg * kDegree);
  const cv::Mat1f grey = Grey(frame.image);
  const int cx = static_cast<int>(std::lround(robot.camera.cx));
  for (int u = cx - 60; u <= cx + 60; u += 20) {
    EXPECT_NEAR(EdgeRow(grey, u), expected, 0.5) << c.robot << " head " << HeadName(c.head) << " d " << c.distance_m
                                                 << " column " << u;
  }
  // The column truth agrees with the same formula (to the bisection's precision).
  EXPECT_NEAR(frame.truth.row_px[cx], expected, 1e-3);
  EXPECT_NEAR(frame.truth.range_m[cx], c.distance_m, 1e-4 * c.distance_m);
  EXPECT_EQ(frame.truth.label[cx], "box");
}

INSTANTIATE_TEST_SUITE_P(Robots, FaceBaseRowTest,
                         ::testing::Values(FaceCase{"rovio-a", Head::kDown, 0.3}, FaceCase{"rovio-a", Head::kDown, 1.0},
                                           FaceCase{"rovio-a", Head::kDown, 3.0}, FaceCase{"rovio-a", Head::kUp, 0.5},
                                           FaceCase{"rovio-a", Head::kUp, 2.0}, FaceCase{"rovio-b", Head::kDown, 0.25},
                                           FaceCase{"rovio-b", Head::kDown, 1.5}, FaceCase{"rovio-b", Head::kUp, 0.6},
                                           FaceCase{"rovio-b", Head::kUp, 3.5}));

// A small bright square far away, facing the robot: its centroid is where cv::projectPoints puts its
// centre, and a pure turn of the robot moves it by the predicted shift.
Scene BeaconScene(const Eigen::Vector3d& beacon) {
  Json json = {
      {"format", "rovio-scene"},
      {"version", 1},
      {"name", "beacon"},
      {"materials",
       {{"dark", {{"texture", "plain"}, {"colors", {{0.05, 0.05, 0.05}}}}},
        {"lamp", {{"texture", "plain"}, {"colors", {{0.9, 0.9, 0.9}}}}}}},
      {"floor", {{"material", "dark"}}},
      {"lighting", {{"contact_shadow", 0.0}, {"under_shadow", 0.0}}},
      {"objects",
       {{{"type", "room"}, {"x_m", {-60.0, 60.0}}, {"y_m", {-60.0, 60.0}}, {"height_m", 20.0}, {"material", "dark"}},
        {{"type", "panel"},
         {"origin", {beacon.x(), beacon.y() - 0.2, beacon.z() - 0.2}},
         {"axis_u", {0.0, 1.0, 0.0}},
         {"axis_v", {0.0, 0.0, 1.0}},
         {"width_m", 0.4},
         {"height_m", 0.4},
         {"material", "lamp"}}}}};
  return SceneFromJson(json, "test:beacon");
}

// Centroid of the beacon in linear light (the standard sRGB decoding), so that
// partly covered pixels weigh by their coverage: within a window around the
// brightest pixel, above the window border's brightest background.
cv::Point2d BrightCentroid(const cv::Mat& bgr) {
  const cv::Mat1f grey = Grey(bgr);
  const auto linear = [&](int v, int u) {
    const double c = grey(v, u) / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  };
  cv::Point peak;
  cv::minMaxLoc(grey, nullptr, nullptr, nullptr, &peak);
  const int r = 25;
  const cv::Rect window = cv::Rect(peak.x - r, peak.y - r, 2 * r + 1, 2 * r + 1) & cv::Rect(0, 0, grey.cols, grey.rows);
  double background = 0.0;
  for (int v = window.y; v < window.br().y; ++v) {
    for (int u = window.x; u < window.br().x; ++u) {
      const bool border = v == window.y || u == window.x || v == window.br().y - 1 || u == window.br().x - 1;
      if (border) background = std::max(background, linear(v, u));
    }
  }
  double sum = 0, su = 0, sv = 0;
  for (int v = window.y; v < window.br().y; ++v) {
    for (int u = window.x; u < window.br().x; ++u) {
      const double w = std::max(0.0, linear(v, u) - background);
      sum += w;
      su += w * u;
      sv += w * v;
    }
  }
  return sum > 0 ? cv::Point2d(su / sum, sv / sum) : cv::Point2d(-1, -1);
}

// Where OpenCV projects a world point for a robot at `yaw`. The camera frame is
// worked out by hand: r is the point relative to the camera in the robot frame
// (x forward, y left, z up); pitching the camera down by p gives camera
// coordinates (-r_y, -(sin p r_x + cos p r_z), cos p r_x - sin p r_z).
cv::Point2d ProjectWithOpenCv(const RobotParams& robot, Head head, double yaw, const Eigen::Vector3d& world) {
  const HeadPose& h = robot.head(head);
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector3d camera_world(c * h.forward_m - s * h.lateral_m, s * h.forward_m + c * h.lateral_m, h.height_m);
  const Eigen::Vector3d d = world - camera_world;
  const double rx = c * d.x() + s * d.y(), ry = -s * d.x() + c * d.y(), rz = d.z();
  const double p = h.pitch_deg * kDegree;
  const cv::Point3d camera(-ry, -(std::sin(p) * rx + std::cos(p) * rz), std::cos(p) * rx - std::sin(p) * rz);
  const cv::Matx33d K(robot.camera.fx, 0, robot.camera.cx, 0, robot.camera.fy, robot.camera.cy, 0, 0, 1);
  cv::Mat dist(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) dist.at<double>(i) = robot.camera.distortion[i];
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(std::vector<cv::Point3d>{camera}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, pixels);
  return pixels[0];
}

// Area centroid of the square's outline as OpenCV projects it (80 points, so
// the lens's curvature of the edges is followed).
cv::Point2d ProjectedSquareCentroid(const RobotParams& robot, double yaw, const Eigen::Vector3d& centre, double size) {
  std::vector<cv::Point2f> outline;
  const Eigen::Vector3d corners[4] = {centre + Eigen::Vector3d(0, -size / 2, -size / 2), centre + Eigen::Vector3d(0, size / 2, -size / 2),
                                      centre + Eigen::Vector3d(0, size / 2, size / 2), centre + Eigen::Vector3d(0, -size / 2, size / 2)};
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d p = corners[k] + (corners[(k + 1) % 4] - corners[k]) * (i / 20.0);
      const cv::Point2d px = ProjectWithOpenCv(robot, Head::kDown, yaw, p);
      outline.emplace_back(static_cast<float>(px.x), static_cast<float>(px.y));
    }
  }
  const cv::Moments m = cv::moments(outline);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

TEST(PureRotationTest, DistantFeatureMovesByPredictedShift) {
  for (const char* name : {"rovio-a", "rovio-b"}) {
    const RobotParams robot = LoadRobot(name);  // with its lens distortion
    const Eigen::Vector3d beacon(25.0, 1.0, 0.6);
    Renderer renderer(BeaconScene(beacon));
    RenderOptions options = ExactOptions();
    options.supersample = 3;
    options.column_truth = false;
    double previous_u = 0.0, previous_expected = 0.0;
    for (double yaw_deg : {0.0, 5.0, 12.0, -9.0}) {
      const double yaw = yaw_deg * kDegree;
      const RenderedFrame frame = renderer.Render(robot, Head::kDown, Pose2D{0, 0, yaw}, FrameLight{}, options, 1);
      const cv::Point2d seen = BrightCentroid(frame.image);
      const cv::Point2d expected = ProjectedSquareCentroid(robot, yaw, beacon, 0.4);
      // With 3x3 supersampling an edge is placed to within 1/6 px, and so is the centroid.
      EXPECT_NEAR(seen.x, expected.x, 0.17) << name << " yaw " << yaw_deg;
      EXPECT_NEAR(seen.y, expected.y, 0.17) << name << " yaw " << yaw_deg;
      if (yaw_deg != 0.0) {
        EXPECT_NEAR(seen.x - previous_u, expected.x - previous_expected, 0.34) << name << " shift to yaw " << yaw_deg;
      }
      previous_u = seen.x;
      previous_expected = expected.x;
    }
  }
}

TEST(PureRotationTest, TurningLeftMovesTheImageRight) {
  // A counter-clockwise turn (yaw > 0) brings things that were ahead to the right
  // of the image: u grows by about fx * tan(yaw) for a far point near the centre.
  // For a far point on the horizon at azimuth a, a camera pitched down by p sees
  // it at u = cx - fx tan(a) / cos(p) (worked out by hand). The beacon is 0.23 deg
  // above the horizon, which moves the prediction by less than the tolerance.
  const RobotParams robot = CleanRobot("rovio-a");
  const HeadPose& head = robot.down;
  const Eigen::Vector3d beacon(30.0, 0.0, 0.21);  // the 0.4 m square clears the floor
  Renderer renderer(BeaconScene(beacon));
  RenderOptions options = ExactOptions();
  options.supersample = 2;
  options.column_truth = false;
  const double p = head.pitch_deg * kDegree;
  for (double yaw_deg : {10.0, -15.0}) {
    const cv::Point2d before = BrightCentroid(renderer.Render(robot, Head::kDown, Pose2D{}, {}, options, 1).image);
    const cv::Point2d after =
        BrightCentroid(renderer.Render(robot, Head::kDown, Pose2D{0, 0, yaw_deg * kDegree}, {}, options, 1).image);
    // Turning by +yaw puts the beacon at azimuth -yaw relative to the robot.
    EXPECT_NEAR(after.x - before.x, robot.camera.fx * std::tan(yaw_deg * kDegree) / std::cos(p), 0.5) << yaw_deg;
  }
}

}  // namespace
}  // namespace rovio
