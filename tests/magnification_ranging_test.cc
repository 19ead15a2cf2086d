// Ranging by feature magnification (core/magnification_ranging.h): the formula
// on exactly projected points, then two rendered views a 0.2 m forward move
// apart, each ranged feature checked against the distance the scene's
// geometry gives for its ray (ground truth from the world, not the method).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/camera_model.h"
#include "core/error.h"
#include "core/magnification_ranging.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "core/json_fields.h"
#include "core/ros_map.h"
#include "eval/magnification_error.h"
#include "tests/command_line_util.h"
#include "tests/render_test_util.h"

namespace rovio {
namespace {

constexpr double kMove = 0.2;

// --------------------------------------------------------------------------
// Hand geometry.

TEST(MagnificationFormula, DistancesFromEachPositionOnSizes) {
  // A feature 0.1 m off the motion axis at forward distance 1.2 m from the first
  // position, 1.0 m from the second: sizes (radial distances on the x = 1 plane)
  // 0.1 / 1.2 and 0.1 / 1.0.
  const double s1 = 0.1 / 1.2, s2 = 0.1 / 1.0;
  EXPECT_NEAR(DepthFromFirstM(s1, s2, kMove), 1.2, 1e-12);   // move * s2 / (s2 - s1): the issue's, from the FIRST
  EXPECT_NEAR(DepthFromSecondM(s1, s2, kMove), 1.0, 1e-12);  // move * s1 / (s2 - s1)
  EXPECT_TRUE(std::isnan(DepthFromSecondM(s2, s1, kMove)));  // shrinking: not an approach
  EXPECT_TRUE(std::isnan(DepthFromSecondM(0.0, s2, kMove)));
}

// Points projected exactly (pitched head, lens distortion) from both camera
// positions: every range, robot-frame point and zero radial residual back.
TEST(MagnificationFormula, ExactProjectionsOfAPitchedDistortingCamera) {
  for (const char* robot_name : {"rovio-a", "rovio-b"}) {
    const RobotParams robot = LoadRobot(robot_name);
    for (Head head : {Head::kDown, Head::kUp}) {
      const HeadRays rays(robot, head);
      const CameraModel& camera = rays.camera();
      const Eigen::Isometry3d cam_to_robot = CameraToRobot(robot.head(head));
      Eigen::Isometry3d cam2_to_robot1 = cam_to_robot;
      cam2_to_robot1.pretranslate(Eigen::Vector3d(kMove, 0.0, 0.0));
      std::mt19937_64 rng(7);
      std::vector<cv::Point2d> first, second;
      std::vector<Eigen::Vector3d> truth;
      while (truth.size() < 200) {
        const Eigen::Vector3d p(std::uniform_real_distribution<double>(0.6, 4.0)(rng),
                                std::uniform_real_distribution<double>(-1.0, 1.0)(rng),
                                std::uniform_real_distribution<double>(0.0, 0.8)(rng));
        const Eigen::Vector3d c1 = cam_to_robot.inverse() * p, c2 = cam2_to_robot1.inverse() * p;
        if (c1.z() < 0.1 || c2.z() < 0.1) continue;
        const Eigen::Vector2d u1 = camera.Project(c1), u2 = camera.Project(c2);
        const auto inside = [&](const Eigen::Vector2d& u) {
          return u.x() >= 0 && u.y() >= 0 && u.x() < robot.width && u.y() < robot.height;
        };
        if (!inside(u1) || !inside(u2)) continue;
        first.emplace_back(u1.x(), u1.y());
        second.emplace_back(u2.x(), u2.y());
        truth.push_back(p);
      }
      const std::vector<MagnifiedPoint> ranged = RangeMatchedPixels(rays, first, second, kMove);
      ASSERT_EQ(ranged.size(), truth.size());
      const Eigen::Vector3d c2 = cam2_to_robot1.translation();
      for (size_t i = 0; i < truth.size(); ++i) {
        const double d2 = truth[i].x() - c2.x();
        EXPECT_NEAR(ranged[i].depth_second_m, d2, 1e-6 * d2) << robot_name << " point " << i;
        EXPECT_NEAR(ranged[i].depth_first_m, d2 + kMove, 1e-6 * d2);
        EXPECT_NEAR((ranged[i].point_robot - truth[i]).norm(), 0.0, 1e-6 * d2);
        EXPECT_NEAR(ranged[i].range_second_m, (truth[i] - c2).head<2>().norm(), 1e-6 * d2);
        EXPECT_LT(ranged[i].radial_residual_px, 1e-6);
      }
    }
  }
}

// A move that is not straight forward (a sideways slip) shows as radial residual.
TEST(MagnificationFormula, SidewaysMotionLeavesTheRadialLine) {
  const RobotParams robot = LoadRobot("rovio-a");
  const HeadRays rays(robot, Head::kDown);
  const Eigen::Isometry3d cam_to_robot = CameraToRobot(robot.down);
  Eigen::Isometry3d cam2 = cam_to_robot;
  cam2.pretranslate(Eigen::Vector3d(kMove, 0.05, 0.0));  // 5 cm to the left as well
  const Eigen::Vector3d p(1.5, -0.4, 0.2);  // off the motion axis to the right
  const Eigen::Vector2d u1 = rays.camera().Project(cam_to_robot.inverse() * p);
  const Eigen::Vector2d u2 = rays.camera().Project(cam2.inverse() * p);
  const std::vector<MagnifiedPoint> ranged =
      RangeMatchedPixels(rays, {{u1.x(), u1.y()}}, {{u2.x(), u2.y()}}, kMove);
  EXPECT_GT(ranged[0].radial_residual_px, 5.0);
}

// --------------------------------------------------------------------------
// Rendered views.

// Robot poses of the pair: the second `kMove` ahead of the first.
struct RenderedPair {
  cv::Mat first, second;
  Eigen::Vector3d second_camera;  // robot frame of the first image
};

// With sensor effects the images also go through JPEG at quality 70, as `rovio synth` writes noisy frames.
cv::Mat AsWritten(const cv::Mat& image, const RenderOptions& options) {
  if (!options.sensor_effects) return image;
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, 70});
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

RenderedPair RenderPair(const Renderer& renderer, const RobotParams& robot, Head head, const RenderOptions& options) {
  RenderedPair pair;
  pair.first = AsWritten(renderer.Render(robot, head, Pose2D{0.0, 0.0, 0.0}, FrameLight{}, options, 1).image, options);
  pair.second = AsWritten(renderer.Render(robot, head, Pose2D{kMove, 0.0, 0.0}, FrameLight{}, options, 2).image, options);
  pair.second_camera = CameraToRobot(robot.head(head)).translation() + Eigen::Vector3d(kMove, 0.0, 0.0);
  return pair;
}

// Axis-aligned box [lo, hi]: the distance along unit `dir` from `origin` to its
// first hit, NaN when the ray misses it.
double RayBoxHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dir[k]) < 1e-15) {
      if (origin[k] < lo[k] || origin[k] > hi[k]) return std::nan("");
      continue;
    }
    double a = (lo[k] - origin[k]) / dir[k], b = (hi[k] - origin[k]) / dir[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1 ? t0 : std::nan("");
}

Scene SceneWith(const Json& objects) {
  Json json = {{"format", "rovio-scene"},
               {"version", 1},
               {"name", "magnification"},
               // Printed cardboard: the built-in cardboard's texture with five times its printing
               // (words, barcode, arrow), so that a box face carries features at every distance.
               {"materials",
                {{"cardboard_printed",
                  {{"texture", "cardboard"}, {"colors", {{0.66, 0.50, 0.33}}}, {"texel_m", 0.002}, {"feature_density", 5.0}}}}},
               {"floor", {{"material", "carpet"}}},
               {"objects", objects}};
  json["objects"].push_back({{"type", "room"}, {"x_m", {-1.0, 7.0}}, {"y_m", {-3.0, 3.0}}, {"material", "wall_paint"}});
  Scene scene = SceneFromJson(json, "test:magnification");
  PrepareSceneTextures(scene, 3);
  return scene;
}

struct ErrorSummary {
  int points = 0;
  double median_relative = std::nan("");  // median |D - truth| / truth
  double p90_relative = std::nan("");
  double median_signed = std::nan("");    // median (D - truth) / truth
};

ErrorSummary Summarise(std::vector<double> relative_signed) {
  ErrorSummary s;
  s.points = static_cast<int>(relative_signed.size());
  if (relative_signed.empty()) return s;
  std::vector<double> abs_err;
  for (double e : relative_signed) abs_err.push_back(std::abs(e));
  std::sort(abs_err.begin(), abs_err.end());
  std::sort(relative_signed.begin(), relative_signed.end());
  s.median_relative = abs_err[abs_err.size() / 2];
  s.p90_relative = abs_err[std::min(abs_err.size() - 1, static_cast<size_t>(0.9 * abs_err.size()))];
  s.median_signed = relative_signed[relative_signed.size() / 2];
  return s;
}

// The relative errors of the ranged points whose second-image ray first hits
// the box [lo, hi] where `accept` says (the true distance: along the motion,
// from the second camera, to that hit).
template <typename Accept>
std::vector<double> ErrorsOnBox(const MagnificationResult& result, const RobotParams& robot, Head head,
                                const Eigen::Vector3d& second_camera, const Eigen::Vector3d& lo,
                                const Eigen::Vector3d& hi, Accept accept) {
  const HeadRays rays(robot, head);
  std::vector<double> errors;
  for (const MagnifiedPoint& p : result.points) {
    const Eigen::Vector3d dir = rays.RayRobot(p.pixel_second.x(), p.pixel_second.y()).normalized();
    const double t = RayBoxHit(second_camera, dir, lo, hi);
    if (!std::isfinite(t)) continue;
    const Eigen::Vector3d hit = second_camera + t * dir;
    if (!accept(hit)) continue;
    const double truth = hit.x() - second_camera.x();
    errors.push_back((p.depth_second_m - truth) / truth);
  }
  return errors;
}

// A cardboard box face square ahead at `distance_m` from the second camera.
ErrorSummary BoxFaceError(const RobotParams& robot, Head head, double distance_m, const RenderOptions& options,
                          const MagnificationOptions& method = {}) {
  const double c2x = CameraToRobot(robot.head(head)).translation().x() + kMove;
  const double face_x = c2x + distance_m;
  const Eigen::Vector3d size(0.3, 0.7, 0.45);
  const Scene scene = SceneWith(Json::array({{{"type", "box"},
                                              {"center", {face_x + size.x() / 2, 0.05}},
                                              {"size_m", {size.x(), size.y(), size.z()}},
                                              {"material", "cardboard_printed"}}}));
  const Renderer renderer(scene);
  const RenderedPair pair = RenderPair(renderer, robot, head, options);
  const MagnificationResult result = RangeByMagnification(pair.first, pair.second, robot, head, kMove, method);
  const Eigen::Vector3d lo(face_x, 0.05 - size.y() / 2, 0.0), hi(face_x + size.x(), 0.05 + size.y() / 2, size.z());
  // On the face itself (not the top, not within 5 mm of its border).
  return Summarise(ErrorsOnBox(result, robot, head, pair.second_camera, lo, hi, [&](const Eigen::Vector3d& hit) {
    return hit.x() < face_x + 1e-6 && std::abs(hit.y() - 0.05) < size.y() / 2 - 0.005 && hit.z() > 0.005 &&
           hit.z() < size.z() - 0.005;
  }));
}

// A desk (the lab's: wood top 0.6 x 1.4 m, 3 cm thick, metal legs) whose front
// edge is `distance_m` ahead of the second camera, its top at `height_m`.
// Error of the points on the top's front 5 cm (its front face and the
// underside just behind it).
ErrorSummary DeskEdgeError(const RobotParams& robot, Head head, double distance_m, double height_m,
                           const RenderOptions& options, const MagnificationOptions& method = {}) {
  const double c2x = CameraToRobot(robot.head(head)).translation().x() + kMove;
  const double front_x = c2x + distance_m;
  const Scene scene = SceneWith(Json::array({{{"type", "desk"},
                                              {"center", {front_x + 0.3, 0.0}},
                                              {"size_m", {0.6, 1.4}},
                                              {"height_m", height_m},
                                              {"material", "wood"}}}));
  const Renderer renderer(scene);
  const RenderedPair pair = RenderPair(renderer, robot, head, options);
  const MagnificationResult result = RangeByMagnification(pair.first, pair.second, robot, head, kMove, method);
  const Eigen::Vector3d lo(front_x, -0.7, height_m - 0.03), hi(front_x + 0.6, 0.7, height_m);
  return Summarise(ErrorsOnBox(result, robot, head, pair.second_camera, lo, hi, [&](const Eigen::Vector3d& hit) {
    return hit.x() < front_x + 0.05 && std::abs(hit.y()) < 0.6;  // clear of the legs at |y| 0.655
  }));
}

void Print(const char* what, double distance_m, const ErrorSummary& e) {
  std::printf("%-40s %.2f m: %4d points, median |error| %5.1f %%, p90 %5.1f %%, median bias %+5.1f %%\n", what,
              distance_m, e.points, 100 * e.median_relative, 100 * e.p90_relative, 100 * e.median_signed);
}

// The issue's requirement: a textured box face within 10 % at 0.5-2 m from a 0.2 m move.
TEST(MagnificationRendered, BoxFaceWithinTenPercentUpToTwoMetres) {
  const RobotParams robot = LoadRobot("rovio-a");  // with its lens distortion
  for (double d : {0.5, 1.0, 1.5, 2.0}) {
    const ErrorSummary e = BoxFaceError(robot, Head::kDown, d, CleanRenderOptions());
    Print("box face, down head, clean render", d, e);
    EXPECT_GE(e.points, 10) << d;
    EXPECT_LT(e.median_relative, 0.10) << d;
    EXPECT_LT(std::abs(e.median_signed), 0.10) << d;
  }
}

// The same with the sensor's noise and blur, and a JPEG round trip, as `rovio synth` writes its noisy datasets.
TEST(MagnificationRendered, BoxFaceWithSensorNoise) {
  const RobotParams robot = LoadRobot("rovio-b");
  RenderOptions noisy;  // sensor effects on
  for (double d : {0.5, 1.0, 2.0}) {
    const ErrorSummary e = BoxFaceError(robot, Head::kUp, d, noisy);
    Print("box face, up head, noisy render (rovio-b)", d, e);
    EXPECT_GE(e.points, 10) << d;
    EXPECT_LT(e.median_relative, 0.10) << d;
  }
}

// The desk's front edge. The lab's desk top (0.74 m) is out of both heads'
// view within 2.5 m (the up head sees at most 13.1 deg above level: 0.59 m
// over a 0.15 m camera needs 2.5 m), so at 0.5-2 m the same desk stands low
// (top at 0.26 m: its front edge in the up head's view from 0.5 m on).
TEST(MagnificationRendered, DeskFrontEdgeWithinTenPercentUpToTwoMetres) {
  const RobotParams robot = LoadRobot("rovio-a");
  for (double d : {0.5, 1.0, 1.5, 2.0}) {
    const ErrorSummary e = DeskEdgeError(robot, Head::kUp, d, 0.26, CleanRenderOptions());
    Print("desk front edge (top at 0.26 m), up head", d, e);
    EXPECT_GE(e.points, 5) << d;
    EXPECT_LT(e.median_relative, 0.10) << d;
    EXPECT_LT(std::abs(e.median_signed), 0.10) << d;
  }
}

// Beyond 2 m the expansion of a 0.2 m move is small (s - 1 = 0.2 / D): the
// error grows about as D^2. Measured and printed; only that it is reported.
TEST(MagnificationRendered, AccuracyBeyondTwoMetresIsReported) {
  const RobotParams robot = LoadRobot("rovio-a");
  for (double d : {2.5, 3.0, 3.5}) {
    const ErrorSummary box = BoxFaceError(robot, Head::kDown, d, CleanRenderOptions());
    Print("box face, down head (beyond 2 m)", d, box);
    if (box.points > 0) {
      EXPECT_TRUE(std::isfinite(box.median_relative));
    }
    // The lab's own desk (top at 0.74 m) where the up head sees its front edge.
    const ErrorSummary desk = DeskEdgeError(robot, Head::kUp, d + 0.3, 0.74, CleanRenderOptions());
    Print("lab desk front edge (top 0.74 m), up head", d + 0.3, desk);
    EXPECT_GT(desk.points, 0);  // the up head sees the lab desk's edge from 2.5 m on
    if (desk.points > 0) {
      EXPECT_TRUE(std::isfinite(desk.median_relative));
    }
  }
}

// The feature types compared on the box face (printed; the default is the best).
TEST(MagnificationRendered, FeatureTypesCompared) {
  const RobotParams robot = LoadRobot("rovio-a");
  for (MagnificationFeatures f : {MagnificationFeatures::kSift, MagnificationFeatures::kOrb, MagnificationFeatures::kAkaze}) {
    MagnificationOptions method;
    method.features = f;
    for (double d : {1.0, 2.0}) {
      const ErrorSummary e = BoxFaceError(robot, Head::kDown, d, CleanRenderOptions(), method);
      std::printf("%-6s", MagnificationFeaturesName(f));
      Print("box face, down head", d, e);
      EXPECT_GT(e.points, 0);
      if (e.points > 0) {
        EXPECT_TRUE(std::isfinite(e.median_relative));
      }
    }
  }
}

TEST(MagnificationRendered, RejectsImagesOfAnotherSize) {
  const RobotParams robot = LoadRobot("rovio-a");
  const cv::Mat small(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat right(robot.height, robot.width, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THROW(RangeByMagnification(small, right, robot, Head::kDown, kMove), InputError);
  EXPECT_THROW(RangeByMagnification(right, right, robot, Head::kDown, 0.0), InputError);
}

// --------------------------------------------------------------------------
// The evaluation's truth: rays cast into scene_truth (eval/magnification_error.h).

TEST(MagnificationTruth, RaysMeetPrismsAndTheFloorWhereHandGeometrySays) {
  const Json truth = Json::parse(R"({"obstacles": [
      {"label": "box", "footprint": [[2, -1], [3, -1], [3, 1], [2, 1]], "z_range_m": [0, 0.5]},
      {"label": "top", "footprint": [[1, -1], [2, -1], [2, 1], [1, 1]], "z_range_m": [0.7, 0.74]}]})");
  const std::vector<TruthPrism> prisms = TruthPrismsFromSceneTruth(truth, "test");
  std::string label;
  // Level ray at 0.2 m: the box face at x = 2.
  EXPECT_NEAR(FirstSurfaceDistanceM(prisms, {0, 0, 0.2}, {1, 0, 0}, &label), 2.0, 1e-12);
  EXPECT_EQ(label, "box");
  // Rising to the top's underside (z 0.7) at x = 1.5: from (0, 0, 0.1) along (1.5, 0, 0.6).
  const Eigen::Vector3d up = Eigen::Vector3d(1.5, 0, 0.6).normalized();
  EXPECT_NEAR(FirstSurfaceDistanceM(prisms, {0, 0, 0.1}, up, &label), std::hypot(1.5, 0.6), 1e-12);
  EXPECT_EQ(label, "top");
  // Down to the floor at x = 0.5.
  const Eigen::Vector3d down = Eigen::Vector3d(0.5, 0, -0.1).normalized();
  EXPECT_NEAR(FirstSurfaceDistanceM(prisms, {0, 0, 0.1}, down, &label), std::hypot(0.5, 0.1), 1e-12);
  EXPECT_EQ(label, "floor");
  // Up and away: nothing.
  EXPECT_TRUE(std::isnan(FirstSurfaceDistanceM(prisms, {0, 0, 0.1}, Eigen::Vector3d(-1, 0, 1).normalized())));
  EXPECT_THROW(TruthPrismsFromSceneTruth(Json::parse(R"({"obstacles": [{"footprint": [[0, 0], [1, 0]]}]})"), "f"),
               InputError);
}

// --------------------------------------------------------------------------
// The dataset format's forward frames (core/dataset.h).

namespace fs = std::filesystem;

Json ForwardManifest(const Json& forward_frame) {
  return {{"format", "rovio-dataset"},
          {"version", 1},
          {"name", "pair"},
          {"frames",
           {{{"id", "s0-0-down"}, {"image", "a.png"}, {"set", "scan"}, {"head", "down"}, {"station", 0}, {"step", 0}},
            forward_frame}}};
}

Json ForwardFrame() {
  return {{"id", "fwd-0-down"}, {"image", "b.png"},  {"set", "forward"},
          {"head", "down"},     {"station", 0},      {"step", 0},
          {"commanded_move", {{"forward_m", 0.2}, {"yaw_deg", 0.0}}}};
}

std::string LoadProblem(const fs::path& dir, const Json& manifest) {
  try {
    DatasetFromJson(manifest, dir.string(), (dir / "manifest.json").string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ForwardFrames, PairWithTheirScanFrameAndRoundTrip) {
  const ScopedTestFolder dir("magnification_manifest");
  for (const char* image : {"a.png", "b.png"}) WriteText(dir.path() / image, "x");
  const Dataset dataset = DatasetFromJson(ForwardManifest(ForwardFrame()), dir.path().string(), "manifest.json");
  const std::vector<ForwardPair> pairs = ForwardPairs(dataset);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].first->id, "s0-0-down");
  EXPECT_EQ(pairs[0].second->id, "fwd-0-down");
  EXPECT_DOUBLE_EQ(pairs[0].move_m, 0.2);
  EXPECT_EQ(DatasetToJson(dataset), DatasetToJson(DatasetFromJson(DatasetToJson(dataset), dir.path().string(), "m")));
  // A manifest without forward frames (every one written before them) has no pairs.
  Json old = ForwardManifest(ForwardFrame());
  old["frames"].erase(1);
  EXPECT_TRUE(ForwardPairs(DatasetFromJson(old, dir.path().string(), "m")).empty());
}

TEST(ForwardFrames, BadForwardFramesNameTheFieldAndTheProblem) {
  const ScopedTestFolder dir("magnification_manifest_bad");
  for (const char* image : {"a.png", "b.png"}) WriteText(dir.path() / image, "x");
  Json frame = ForwardFrame();
  frame["commanded_move"]["yaw_deg"] = 5.0;
  EXPECT_TRUE(Contains(LoadProblem(dir.path(), ForwardManifest(frame)), "frames[1].commanded_move.yaw_deg"));
  frame = ForwardFrame();
  frame["commanded_move"]["forward_m"] = -0.2;
  EXPECT_TRUE(Contains(LoadProblem(dir.path(), ForwardManifest(frame)), "frames[1].commanded_move.forward_m"));
  frame = ForwardFrame();
  frame.erase("commanded_move");
  EXPECT_TRUE(Contains(LoadProblem(dir.path(), ForwardManifest(frame)), "frames[1].commanded_move: missing"));
  frame = ForwardFrame();
  frame["step"] = 4;  // no scan frame of step 4
  const std::string problem = LoadProblem(dir.path(), ForwardManifest(frame));
  EXPECT_TRUE(Contains(problem, "frames[1]")) << problem;
  EXPECT_TRUE(Contains(problem, "no scan frame")) << problem;
}

// --------------------------------------------------------------------------
// The command line: rovio synth's forward set, rovio-mapper --magnification.

// Occupied cell centres of a map on the front strip of a desk top's footprint
// (an axis-aligned rectangle): its first `depth_m` from the smallest x, clear
// of its legs (`leg_clearance_m` in from both sides along y).
int OccupiedOnFrontStrip(const std::vector<Eigen::Vector2d>& occupied, const Json& footprint, double depth_m,
                         double leg_clearance_m) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
  for (const Json& p : footprint) {
    const Eigen::Vector2d q(p[0].get<double>(), p[1].get<double>());
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  int n = 0;
  for (const Eigen::Vector2d& c : occupied) {
    n += c.x() >= lo.x() && c.x() <= lo.x() + depth_m && c.y() >= lo.y() + leg_clearance_m &&
         c.y() <= hi.y() - leg_clearance_m;
  }
  return n;
}

TEST(MagnificationCommandLine, SynthForwardPairsAndTheMapperMapsTheLabDesk) {
  const ScopedTestFolder scratch("magnification_cli");
  const fs::path data = scratch.path() / "lab";
  CommandResult r = RunCommand(RovioBinary(),
                               "synth " + ShellQuote(data.string()) + " --sets scan,forward --clean --seed 3 --quiet",
                               scratch.path());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "forward")) << r.out;
  const Dataset dataset = LoadDataset(data.string());
  const std::vector<ForwardPair> pairs = ForwardPairs(dataset);
  // Every third of 18 steps at both stations, both heads (none blocked in the lab at 0.2 m).
  EXPECT_EQ(pairs.size(), 2u * 6u * 2u);
  for (const ForwardPair& p : pairs) {
    EXPECT_DOUBLE_EQ(p.move_m, 0.2);
    // The forward frame's true pose is the scan frame's, 0.2 m along its heading.
    const FramePose& a = *p.first->pose_truth;
    const FramePose& b = *p.second->pose_truth;
    EXPECT_NEAR(b.x_m - a.x_m, 0.2 * std::cos(DegToRad(a.yaw_deg)), 2e-6);
    EXPECT_NEAR(b.y_m - a.y_m, 0.2 * std::sin(DegToRad(a.yaw_deg)), 2e-6);
    EXPECT_NEAR(std::remainder(b.yaw_deg - a.yaw_deg, 360.0), 0.0, 2e-6);
  }
  EXPECT_EQ(dataset.generator.at("forward_m").get<double>(), 0.2);
  // rovio dataset check knows the set: no problem with any forward frame.
  r = RunCommand(RovioBinary(), "dataset check " + ShellQuote(data.string()), scratch.path());
  EXPECT_TRUE(Contains(r.out + r.err, "forward: 24 frames")) << r.out << r.err;
  EXPECT_FALSE(Contains(r.out + r.err, "frames[")) << r.out << r.err;

  const std::string params = ShellQuote((data / "robot_truth.params.json").string());
  const std::string plain = (scratch.path() / "plain").string(), magnified = (scratch.path() / "magnified").string();
  r = RunCommand(AppBinary("rovio-mapper"),
                 "--params " + params + " --scan " + ShellQuote(data.string()) + " --out " + ShellQuote(plain) + " --quiet",
                 scratch.path());
  ASSERT_EQ(r.code, 0) << r.err;
  r = RunCommand(AppBinary("rovio-mapper"),
                 "--params " + params + " --scan " + ShellQuote(data.string()) + " --out " + ShellQuote(magnified) +
                     " --magnification",
                 scratch.path());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Contains(r.err, "rovio-mapper: magnification: 24 forward pairs")) << r.err;
  const Json summary = ReadJsonFile((fs::path(magnified) / "scan.json").string()).at("magnification");
  EXPECT_EQ(summary.at("pairs").get<int>(), 24);
  EXPECT_GT(summary.at("cells").get<int>(), 0);

  // The desk top (scene_truth: the desk's part off the floor), which the floor
  // ranging cannot map: cells at its front edge only with magnification.
  Json desk_top;
  for (const Json& o : dataset.scene_truth.at("obstacles")) {
    if (o.at("label") == "desk" && !o.at("touches_floor").get<bool>()) desk_top = o;
  }
  ASSERT_FALSE(desk_top.is_null());
  const auto occupied = [](const std::string& dir) {
    return RosMapToGrid(LoadRosMap((fs::path(dir) / "map.yaml").string())).OccupiedCentres();
  };
  // Its front 15 cm, clear of the legs (0.045 m square, at the corners).
  const int without = OccupiedOnFrontStrip(occupied(plain), desk_top.at("footprint"), 0.15, 0.12);
  const int with = OccupiedOnFrontStrip(occupied(magnified), desk_top.at("footprint"), 0.15, 0.12);
  std::printf("occupied cells on the lab desk top's front 15 cm: %d without, %d with --magnification\n", without, with);
  // (The floor ranging's few cells there are the ends of rays that passed under the top.)
  EXPECT_GE(with, without + 3);
  // Nothing is cleared by magnification: every cell free with it was free without it.
  const OccupancyGrid a = RosMapToGrid(LoadRosMap((fs::path(plain) / "map.yaml").string()));
  const OccupancyGrid b = RosMapToGrid(LoadRosMap((fs::path(magnified) / "map.yaml").string()));
  int newly_free = 0;
  const cv::Mat1b states = b.States();
  for (int row = 0; row < states.rows; ++row) {
    for (int col = 0; col < states.cols; ++col) {
      if (states(row, col) != static_cast<uint8_t>(CellState::kFree)) continue;
      const double cell = b.geometry().cell_m;
      const Eigen::Vector2d xy(b.geometry().origin_x_m + (col + 0.5) * cell, b.geometry().origin_y_m + (row + 0.5) * cell);
      newly_free += a.StateAt(xy) != CellState::kFree;
    }
  }
  EXPECT_EQ(newly_free, 0);

  // rovio evaluate: the forward source's error by distance, against the world.
  const std::string report = (scratch.path() / "report").string();
  r = RunCommand(RovioBinary(),
                 "evaluate " + ShellQuote(data.string()) + " --params " + params + " --report " + ShellQuote(report) +
                     " --sections ranging",
                 scratch.path());
  ASSERT_EQ(r.code, 0) << r.err;
  const Json ranging = ReadJsonFile((fs::path(report) / "metrics.json").string()).at("ranging");
  EXPECT_NE(std::find(ranging.at("sources").begin(), ranging.at("sources").end(), "forward"),
            ranging.at("sources").end());
  EXPECT_EQ(ranging.at("forward_pairs").get<int>(), 24);
  int banded = 0;
  for (const Json& b : ranging.at("bands")) {
    if (b.at("method") != "magnification" || b.at("unit") != "m" || b.at("n").get<int>() == 0) continue;
    banded += b.at("n").get<int>();
    const double from = b.at("from_m").get<double>();
    std::printf("lab, clean: magnification %-10s n %4d median |e| %.3f m\n", b.at("band").get<std::string>().c_str(),
                b.at("n").get<int>(), b.at("median_abs_m").get<double>());
    // Where the lab gives many points (its walls and boxes at 1.5-3 m): a median within 10 % of the band's start.
    if (from >= 1.5 && from < 3.0 && b.at("n").get<int>() >= 20) EXPECT_LT(b.at("median_abs_m").get<double>(), 0.1 * from);
  }
  EXPECT_GT(banded, 100);
  EXPECT_TRUE(Contains(ReadText(fs::path(report) / "report.md"), "Error on forward pairs (ranging by magnification)"));

  // Without forward frames: one line naming the manifest, exit 2, no output.
  const fs::path bare = scratch.path() / "bare";
  fs::create_directories(bare);
  fs::create_directory_symlink(data / "images", bare / "images");
  Json manifest = ReadJsonFile((data / "manifest.json").string());
  Json frames = Json::array();
  for (const Json& f : manifest.at("frames")) {
    if (f.at("set") != "forward") frames.push_back(f);
  }
  manifest["frames"] = frames;
  manifest.erase("truth_params");
  for (Json& f : manifest["frames"]) f.erase("truth_columns");
  WriteText(bare / "manifest.json", manifest.dump());
  const std::string none = (scratch.path() / "none").string();
  r = RunCommand(AppBinary("rovio-mapper"),
                 "--params " + params + " --scan " + ShellQuote(bare.string()) + " --out " + ShellQuote(none) +
                     " --magnification",
                 scratch.path());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(LineCount(r.err), 1u) << r.err;
  EXPECT_TRUE(Contains(r.err, (bare / "manifest.json").string() + ": frames: --magnification needs forward frames"))
      << r.err;
  EXPECT_FALSE(fs::exists(none));
}

TEST(MagnificationCommandLine, SynthRejectsAForwardSetWithoutTheScan) {
  const ScopedTestFolder scratch("magnification_cli_bad");
  const fs::path out = scratch.path() / "out";
  for (const std::string& args : {std::string("--sets forward"), std::string("--sets scan,forward --forward-m 0"),
                                  std::string("--sets scan,forward --forward-every 0")}) {
    const CommandResult r = RunCommand(RovioBinary(), "synth " + ShellQuote(out.string()) + " " + args, scratch.path());
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(LineCount(r.err), 1u) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

}  // namespace
}  // namespace rovio
