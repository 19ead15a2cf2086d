// Rotation between two frames of a robot turning in place, checked against the
// synthetic lab's ground truth (the poses the frames were rendered at, and the
// column truth's ranges), geometry worked out by hand (parallax of the camera's
// offset from the rotation axis, a pure image shift under the papers' linear
// rule) and what unrelated or empty views must give.

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/lost_turn.h"
#include "core/rotation_estimation.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

const std::vector<RotationMethod> kAllMethods = {RotationMethod::kSift, RotationMethod::kOrb,
                                                 RotationMethod::kAkaze, RotationMethod::kPhase};

// Headings of the lab (degrees from world x) whose views hold enough texture
// for every method: 0 faces the desk, chair, boxes and posters; 60 the
// "ROVIO ROBOT" box and the boxes along the left wall. (Facing 180 sees a
// nearly plain wall and a plain foam board: feature methods then say not ok.)
const std::vector<double> kTexturedStartsDeg = {0.0, 60.0};
// The scan's 20 deg step, and a small and a negative turn.
const std::vector<double> kTurnsDeg = {20.0, 10.0, -15.0};

// The robot with its camera centre moved onto the rotation axis: a turn is then
// a pure rotation of the camera, with no parallax at all.
RobotParams CentredCamera(RobotParams robot) {
  for (Head head : {Head::kDown, Head::kUp}) {
    robot.head(head).forward_m = 0.0;
    robot.head(head).lateral_m = 0.0;
  }
  robot.robot += "-centred";
  return robot;
}

cv::Mat JpegRoundTrip(const cv::Mat& image, int quality) {
  std::vector<uchar> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

// Renders of the built-in lab, cached: several tests use the same frames.
class LabFrames {
 public:
  static LabFrames& Get() {
    static LabFrames frames;
    return frames;
  }

  // Clean (supersample 2, no sensor effects, PNG-exact) or noisy (sensor
  // effects, then JPEG at quality 70 like the Rovio's stream).
  const RenderedFrame& Frame(const RobotParams& robot, Head head, double yaw_deg, bool noisy, uint64_t seed = 1) {
    const auto key = std::make_tuple(robot.robot, head, yaw_deg, noisy, seed);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    RenderOptions options;
    options.supersample = 2;
    options.sensor_effects = noisy;
    RenderedFrame frame = renderer_->Render(robot, head, Pose2D{0.0, 0.0, yaw_deg * kDegree}, FrameLight{}, options, seed);
    if (noisy) frame.image = JpegRoundTrip(frame.image, 70);
    return cache_.emplace(key, std::move(frame)).first->second;
  }

 private:
  LabFrames() {
    Scene scene = LoadWorld("lab");
    PrepareSceneTextures(scene, 1);
    renderer_ = std::make_unique<Renderer>(std::move(scene));
  }

  std::unique_ptr<Renderer> renderer_;
  std::map<std::tuple<std::string, Head, double, bool, uint64_t>, RenderedFrame> cache_;
};

RotationOptions OptionsFor(RotationMethod method, ShiftToAngle rule = ShiftToAngle::kCameraModel) {
  RotationOptions options;
  options.method = method;
  options.shift_to_angle = rule;
  return options;
}

std::string Describe(const RobotParams& robot, RotationMethod method, double start_deg, double turn_deg,
                     const RotationEstimate& e) {
  return robot.robot + " " + RotationMethodName(method) + " from " + std::to_string(start_deg) + " turning " +
         std::to_string(turn_deg) + " deg: estimate " + std::to_string(e.yaw_rad / kDegree) + " (inliers " +
         std::to_string(e.inliers) + ", response " + std::to_string(e.response) + ", " + e.reason + ")";
}

// ---------------------------------------------------------------------------
// Checks on lab renders. Each test runs in its own process, and preparing the
// lab's textures and a camera's ray map costs more than a frame, so the checks
// are grouped into two tests (clean, noisy) that share their frames.

// With the camera on the rotation axis every method must recover the true turn
// (measured: SIFT 0.01, ORB 0.03, AKAZE 0.03, phase 0.05 deg worst over 12
// headings, both robots and heads).
void ExpectCentredCameraRecoversTheTurn(const RobotParams& real_robot) {
  const RobotParams robot = CentredCamera(real_robot);
  for (RotationMethod method : kAllMethods) {
    const RotationEstimator estimator(robot, Head::kDown, OptionsFor(method));
    for (double start : kTexturedStartsDeg) {
      const cv::Mat& before = LabFrames::Get().Frame(robot, Head::kDown, start, false).image;
      for (double turn : kTurnsDeg) {
        const cv::Mat& after = LabFrames::Get().Frame(robot, Head::kDown, start + turn, false).image;
        const RotationEstimate e = estimator.Estimate(before, after);
        EXPECT_TRUE(e.ok) << Describe(robot, method, start, turn, e);
        EXPECT_NEAR(e.yaw_rad / kDegree, turn, 0.1) << Describe(robot, method, start, turn, e);
        // A counter-clockwise turn moves the content to the right.
        EXPECT_EQ(e.shift_px > 0.0, turn > 0.0) << Describe(robot, method, start, turn, e);
      }
    }
  }
}

// The real robots' cameras sit 36-55 mm ahead of the rotation axis. With the
// column truth's ranges as hints the parallax is removed per match: within
// 0.3 deg (measured worst over 11 headings: SIFT 0.14, ORB 0.09, AKAZE 0.21,
// phase 0.40 deg).
void ExpectRangeHintsRemoveTheParallax(const RobotParams& robot, Head head, const std::vector<double>& starts_deg) {
  for (RotationMethod method : kAllMethods) {
    const RotationEstimator estimator(robot, head, OptionsFor(method));
    for (double start : starts_deg) {
      const RenderedFrame& before = LabFrames::Get().Frame(robot, head, start, false);
      RotationHints hints;
      hints.before_range_m = before.truth.range_m;
      for (double turn : kTurnsDeg) {
        const cv::Mat& after = LabFrames::Get().Frame(robot, head, start + turn, false).image;
        const RotationEstimate e = estimator.Estimate(before.image, after, hints);
        EXPECT_TRUE(e.ok) << HeadName(head) << " " << Describe(robot, method, start, turn, e);
        EXPECT_NEAR(e.yaw_rad / kDegree, turn, 0.3) << HeadName(head) << " " << Describe(robot, method, start, turn, e);
      }
    }
  }
}

// Without range hints the camera's offset f from the rotation axis biases the
// estimate. Worked out by hand: a point at distance D from the axis and bearing
// phi is seen from the camera at bearing phi + (f / D) sin(phi) to first order,
// so a turn by t reads t + (f / D) (sin(phi) - sin(phi - t)), an overestimate of
// at most (f / D) 2 sin(|t| / 2), largest for the nearest things in view. The
// nearest is bounded by the column truth's smallest range of the view.
void ExpectParallaxOverestimateWithinBound(const RobotParams& robot, const std::vector<double>& starts_deg) {
  const double offset_m = robot.down.forward_m;
  for (RotationMethod method : kAllMethods) {
    const RotationEstimator estimator(robot, Head::kDown, OptionsFor(method));
    for (double start : starts_deg) {
      const RenderedFrame& before = LabFrames::Get().Frame(robot, Head::kDown, start, false);
      double nearest_m = std::numeric_limits<double>::infinity();
      for (double r : before.truth.range_m) {
        if (std::isfinite(r)) nearest_m = std::min(nearest_m, r);
      }
      ASSERT_TRUE(std::isfinite(nearest_m));
      for (double turn : kTurnsDeg) {
        const cv::Mat& after = LabFrames::Get().Frame(robot, Head::kDown, start + turn, false).image;
        const RotationEstimate e = estimator.Estimate(before.image, after);
        ASSERT_TRUE(e.ok) << Describe(robot, method, start, turn, e);
        const double bound_deg = offset_m / nearest_m * 2.0 * std::sin(std::abs(turn) * kDegree / 2.0) / kDegree;
        const double overestimate_deg = (e.yaw_rad / kDegree - turn) * (turn > 0 ? 1.0 : -1.0);
        // 0.05 deg: the centred camera's measured accuracy.
        EXPECT_GT(overestimate_deg, -0.05) << Describe(robot, method, start, turn, e);
        EXPECT_LT(overestimate_deg, bound_deg + 0.05) << "bound " << bound_deg << ": "
                                                      << Describe(robot, method, start, turn, e);
      }
    }
  }
}

// The commanded turn crops the columns searched (fewer keypoints) and the answer
// stays the same.
void ExpectPredictedTurnCropsColumns(const RobotParams& robot) {
  const RenderedFrame& before = LabFrames::Get().Frame(robot, Head::kDown, 0.0, false);
  const cv::Mat& after = LabFrames::Get().Frame(robot, Head::kDown, 20.0, false).image;
  for (RotationMethod method : {RotationMethod::kSift, RotationMethod::kOrb, RotationMethod::kAkaze}) {
    const RotationEstimator estimator(robot, Head::kDown, OptionsFor(method));
    RotationHints hints;
    hints.before_range_m = before.truth.range_m;
    const RotationEstimate full = estimator.Estimate(before.image, after, hints);
    hints.predicted_yaw_rad = 20.0 * kDegree;
    const RotationEstimate cropped = estimator.Estimate(before.image, after, hints);
    EXPECT_TRUE(cropped.ok) << RotationMethodName(method) << " " << cropped.reason;
    EXPECT_LT(cropped.keypoints_before, full.keypoints_before) << RotationMethodName(method);
    EXPECT_LT(cropped.keypoints_after, full.keypoints_after) << RotationMethodName(method);
    EXPECT_NEAR(cropped.yaw_rad / kDegree, 20.0, 0.3) << RotationMethodName(method);
  }
}

// The papers' linear rule, angle = shift * hfov / width: an image moved right by
// exactly 24 px must read 24 px, i.e. 24 * hfov / width.
void ExpectLinearRuleOnPureImageShift(const RobotParams& robot) {
  const cv::Mat& image = LabFrames::Get().Frame(robot, Head::kDown, 0.0, false).image;
  const double shift_px = 24.0;
  cv::Mat moved;
  const cv::Matx23d translation(1, 0, shift_px, 0, 1, 0);
  cv::warpAffine(image, moved, translation, image.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  const double expected_deg = shift_px * robot.hfov_deg / robot.width;  // 1.83 deg for rovio-a
  for (RotationMethod method : kAllMethods) {
    const RotationEstimate e =
        RotationEstimator(robot, Head::kDown, OptionsFor(method, ShiftToAngle::kLinear)).Estimate(image, moved);
    EXPECT_TRUE(e.ok) << RotationMethodName(method) << " " << e.reason;
    EXPECT_NEAR(e.shift_px, shift_px, 0.05) << RotationMethodName(method);
    EXPECT_NEAR(e.yaw_rad / kDegree, expected_deg, 0.05 * robot.hfov_deg / robot.width) << RotationMethodName(method);
  }
}

// The range of what the linear rule can read for a turn by turn_deg (> 0) of
// the centred camera, worked out from the camera's geometry and not from the
// estimator: each match reads its column shift times hfov / width, and the
// estimate is a median of the matches' readings, so it lies within the range of
// one feature's reading over every place a feature can be seen in both frames.
// The column shift of a feature is not the same everywhere: the pinhole stretches
// the image's edges (a bearing's column goes as tan), the head's pitch makes
// rows above and below the horizon move by different amounts (a turn about the
// vertical moves a ray of elevation e along a circle of radius cos e), and the
// lens's distortion (OpenCV's radial-tangential model) shrinks the shifts
// towards the corners. The rays are written out here: azimuth a (left > 0) and
// elevation e (up > 0) to the level camera (x right, y down, z ahead), pitched
// down by the head's pitch, projected and distorted; a turn by t to the left
// moves every ray's azimuth by -t. Sampled every 0.1 deg over +-30 deg.
std::pair<double, double> LinearRuleReadingRangeDeg(const RobotParams& robot, Head head, double turn_deg) {
  const CameraIntrinsics& c = robot.camera;
  const double pitch = robot.head(head).pitch_deg * kDegree;
  const auto project = [&](double a, double e, cv::Point2d& pixel) {
    const double x = -std::cos(e) * std::sin(a), y = -std::sin(e), z = std::cos(e) * std::cos(a);
    const double yc = y * std::cos(pitch) - z * std::sin(pitch), zc = y * std::sin(pitch) + z * std::cos(pitch);
    if (zc <= 0.0) return false;
    const double xn = x / zc, yn = yc / zc, r2 = xn * xn + yn * yn;
    const auto& [k1, k2, p1, p2, k3] = c.distortion;
    const double radial = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    const double xd = xn * radial + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn);
    const double yd = yn * radial + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn;
    pixel = {c.fx * xd + c.cx, c.fy * yd + c.cy};
    return pixel.x >= 0.0 && pixel.y >= 0.0 && pixel.x < robot.width && pixel.y < robot.height;
  };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = -300; i <= 300; ++i) {
    for (int j = -300; j <= 300; ++j) {
      const double a = i * 0.1 * kDegree, e = j * 0.1 * kDegree;
      cv::Point2d before, after;
      if (!project(a, e, before) || !project(a - turn_deg * kDegree, e, after)) continue;
      const double reading = (after.x - before.x) * robot.hfov_deg / robot.width;
      lo = std::min(lo, reading);
      hi = std::max(hi, reading);
    }
  }
  return {lo, hi};
}

// On real turns the linear rule ignores the lens and perspective: the feature
// methods' estimates lie within the range the rule can read for that turn
// (LinearRuleReadingRangeDeg; for rovio-a's down head about 2.6 deg under to
// 0.3 deg over a 20 deg turn, 1.3 under to 0.5 over a 10 deg one: the rule reads
// low near the image's centre and high at its edges), widened by 1 px of column
// shift (half a pixel of keypoint localisation in each frame: 1 * hfov / width =
// 0.08 deg).
void ExpectLinearRuleWithinGeometricBound(const RobotParams& real_robot) {
  const RobotParams robot = CentredCamera(real_robot);
  const double slack_deg = 1.0 * robot.hfov_deg / robot.width;
  const cv::Mat& before = LabFrames::Get().Frame(robot, Head::kDown, 0.0, false).image;
  for (double turn : kTurnsDeg) {
    const auto [lo, hi] = LinearRuleReadingRangeDeg(robot, Head::kDown, std::abs(turn));
    ASSERT_LT(lo, std::abs(turn));
    ASSERT_GT(hi, std::abs(turn));
    for (RotationMethod method : {RotationMethod::kSift, RotationMethod::kOrb, RotationMethod::kAkaze}) {
      const RotationEstimator estimator(robot, Head::kDown, OptionsFor(method, ShiftToAngle::kLinear));
      const cv::Mat& after = LabFrames::Get().Frame(robot, Head::kDown, turn, false).image;
      const RotationEstimate e = estimator.Estimate(before, after);
      EXPECT_TRUE(e.ok) << Describe(robot, method, 0.0, turn, e);
      const double magnitude_deg = e.yaw_rad / kDegree * (turn > 0.0 ? 1.0 : -1.0);
      EXPECT_GE(magnitude_deg, lo - slack_deg) << "range " << lo << ".." << hi << ": " << Describe(robot, method, 0.0, turn, e);
      EXPECT_LE(magnitude_deg, hi + slack_deg) << "range " << lo << ".." << hi << ": " << Describe(robot, method, 0.0, turn, e);
    }
  }
}

TEST(RotationLabTest, CleanRenders) {
  const RobotParams rovio_a = LoadRobot("rovio-a");
  const RobotParams rovio_b = LoadRobot("rovio-b");
  {
    SCOPED_TRACE("centred camera");
    ExpectCentredCameraRecoversTheTurn(rovio_a);
  }
  {
    SCOPED_TRACE("range hints");
    ExpectRangeHintsRemoveTheParallax(rovio_a, Head::kDown, kTexturedStartsDeg);
    ExpectRangeHintsRemoveTheParallax(rovio_b, Head::kDown, {0.0});
    ExpectRangeHintsRemoveTheParallax(rovio_a, Head::kUp, {0.0});
  }
  {
    SCOPED_TRACE("parallax without hints");
    ExpectParallaxOverestimateWithinBound(rovio_a, kTexturedStartsDeg);
    ExpectParallaxOverestimateWithinBound(rovio_b, {0.0});
  }
  {
    SCOPED_TRACE("predicted turn");
    ExpectPredictedTurnCropsColumns(rovio_a);
  }
  {
    SCOPED_TRACE("linear rule");
    ExpectLinearRuleOnPureImageShift(rovio_a);
    ExpectLinearRuleWithinGeometricBound(rovio_a);
  }
}

// Sensor noise, lens blur and JPEG at quality 70: still within 0.3 deg with range
// hints (measured worst over 11 headings: SIFT 0.18, ORB 0.12, AKAZE 0.16 deg;
// phase 0.53 deg facing the plain wall at 180 deg; under 0.03 deg on these headings).
void ExpectNoisyTurnsWithinBound(const RobotParams& robot) {
  for (RotationMethod method : kAllMethods) {
    const RotationEstimator estimator(robot, Head::kDown, OptionsFor(method));
    for (double start : kTexturedStartsDeg) {
      const RenderedFrame& before = LabFrames::Get().Frame(robot, Head::kDown, start, true);
      RotationHints hints;
      hints.before_range_m = before.truth.range_m;
      for (double turn : kTurnsDeg) {
        const cv::Mat& after = LabFrames::Get().Frame(robot, Head::kDown, start + turn, true).image;
        const RotationEstimate e = estimator.Estimate(before.image, after, hints);
        EXPECT_TRUE(e.ok) << Describe(robot, method, start, turn, e);
        EXPECT_NEAR(e.yaw_rad / kDegree, turn, 0.3) << Describe(robot, method, start, turn, e);
      }
    }
  }
}

void ExpectIdenticalFramesGiveZero(const RobotParams& robot) {
  const cv::Mat& image = LabFrames::Get().Frame(robot, Head::kDown, 60.0, true).image;
  for (RotationMethod method : kAllMethods) {
    const RotationEstimate e = RotationEstimator(robot, Head::kDown, OptionsFor(method)).Estimate(image, image);
    EXPECT_TRUE(e.ok) << RotationMethodName(method) << " " << e.reason;
    EXPECT_NEAR(e.yaw_rad, 0.0, 1e-4 * kDegree) << RotationMethodName(method);
  }
}

// A lost turn command: the robot did not move, only the sensor noise differs.
// The commanded 20 deg is passed as the prediction, as the mapper would.
void ExpectLostTurnReadsZero(const RobotParams& robot) {
  const cv::Mat& before = LabFrames::Get().Frame(robot, Head::kDown, 0.0, true, 1).image;
  const cv::Mat& after = LabFrames::Get().Frame(robot, Head::kDown, 0.0, true, 2).image;
  for (RotationMethod method : kAllMethods) {
    const RotationEstimator estimator(robot, Head::kDown, OptionsFor(method));
    for (bool predicted : {false, true}) {
      RotationHints hints;
      if (predicted) hints.predicted_yaw_rad = 20.0 * kDegree;
      const RotationEstimate e = estimator.Estimate(before, after, hints);
      EXPECT_TRUE(e.ok) << RotationMethodName(method) << " predicted " << predicted << ": " << e.reason;
      EXPECT_NEAR(e.yaw_rad / kDegree, 0.0, 0.05) << RotationMethodName(method) << " predicted " << predicted;
    }
  }
}

// Views that do not overlap, and views with nothing in them: no method may claim
// a turn (in a sweep of all 336 lab pairs at least 90 deg apart, both robots and
// heads, clean and noisy, none was ok).
void ExpectUnrelatedOrEmptyViewsNotOk(const RobotParams& robot) {
  LabFrames& lab = LabFrames::Get();
  const cv::Mat& ahead = lab.Frame(robot, Head::kDown, 0.0, true).image;
  const cv::Mat& behind = lab.Frame(robot, Head::kDown, 180.0, true).image;  // the near-plain wall
  const cv::Mat& left = lab.Frame(robot, Head::kDown, 90.0, true).image;
  const cv::Mat black = cv::Mat::zeros(ahead.size(), ahead.type());
  const cv::Mat grey(ahead.size(), ahead.type(), cv::Scalar(128, 128, 128));
  const std::vector<std::pair<std::string, std::pair<const cv::Mat*, const cv::Mat*>>> pairs = {
      {"ahead/behind", {&ahead, &behind}}, {"behind/ahead", {&behind, &ahead}}, {"ahead/left", {&ahead, &left}},
      {"left/behind", {&left, &behind}},   {"ahead/black", {&ahead, &black}},   {"black/ahead", {&black, &ahead}},
      {"black/black", {&black, &black}},   {"grey/ahead", {&grey, &ahead}}};
  for (RotationMethod method : kAllMethods) {
    const RotationEstimator estimator(robot, Head::kDown, OptionsFor(method));
    for (const auto& [what, images] : pairs) {
      const RotationEstimate e = estimator.Estimate(*images.first, *images.second);
      EXPECT_FALSE(e.ok) << RotationMethodName(method) << " " << what << ": " << e.yaw_rad / kDegree << " deg";
      EXPECT_FALSE(e.reason.empty()) << RotationMethodName(method) << " " << what;
    }
  }
}

TEST(RotationLabTest, NoisyRenders) {
  const RobotParams rovio_a = LoadRobot("rovio-a");
  {
    SCOPED_TRACE("noisy turns");
    ExpectNoisyTurnsWithinBound(rovio_a);
  }
  {
    SCOPED_TRACE("identical frames");
    ExpectIdenticalFramesGiveZero(rovio_a);
  }
  {
    SCOPED_TRACE("lost turn");
    ExpectLostTurnReadsZero(rovio_a);
  }
  {
    SCOPED_TRACE("unrelated views");
    ExpectUnrelatedOrEmptyViewsNotOk(rovio_a);
  }
}

// ---------------------------------------------------------------------------
// Bad input.

TEST(RotationInputTest, BadImagesAreInputErrors) {
  const RobotParams robot = LoadRobot("rovio-a");
  const RotationEstimator estimator(robot, Head::kDown, OptionsFor(RotationMethod::kOrb));
  const cv::Mat good(480, 640, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_EQ(ThrowsInputError([&] { estimator.Estimate(cv::Mat(), good); }).field(), "before");
  EXPECT_EQ(ThrowsInputError([&] { estimator.Estimate(good, cv::Mat()); }).field(), "after");
  const cv::Mat small(240, 320, CV_8UC3, cv::Scalar(10, 20, 30));
  const InputError different = ThrowsInputError([&] { estimator.Estimate(good, small); });
  EXPECT_EQ(different.field(), "after");
  EXPECT_NE(different.problem().find("320x240"), std::string::npos) << different.what();
  const InputError wrong_size = ThrowsInputError([&] { estimator.Estimate(small, small); });
  EXPECT_NE(wrong_size.problem().find("640x480"), std::string::npos) << wrong_size.what();
  const cv::Mat deep(480, 640, CV_16UC1, cv::Scalar(0));
  EXPECT_EQ(ThrowsInputError([&] { estimator.Estimate(deep, deep); }).field(), "before");
}

TEST(RotationInputTest, BadHintsAreInputErrors) {
  const RobotParams robot = LoadRobot("rovio-a");
  const RotationEstimator estimator(robot, Head::kDown, OptionsFor(RotationMethod::kPhase));
  const cv::Mat good(480, 640, CV_8UC1, cv::Scalar(10));
  RotationHints nan_turn;
  nan_turn.predicted_yaw_rad = std::nan("");
  EXPECT_EQ(ThrowsInputError([&] { estimator.Estimate(good, good, nan_turn); }).field(), "hints.predicted_yaw_rad");
  RotationHints short_ranges;
  short_ranges.before_range_m.assign(320, 1.0);
  EXPECT_EQ(ThrowsInputError([&] { estimator.Estimate(good, good, short_ranges); }).field(), "hints.before_range_m");
  RotationHints negative_range;
  negative_range.before_range_m.assign(640, std::nan(""));  // unknown everywhere is fine ...
  negative_range.before_range_m[7] = -1.0;                  // ... a negative range is not
  EXPECT_EQ(ThrowsInputError([&] { estimator.Estimate(good, good, negative_range); }).field(),
            "hints.before_range_m[7]");
}

TEST(RotationInputTest, BadOptionsAreInputErrors) {
  const RobotParams robot = LoadRobot("rovio-a");
  RotationOptions band;
  band.band_top_fraction = 0.5;
  band.band_bottom_fraction = 0.4;
  EXPECT_EQ(ThrowsInputError([&] { RotationEstimator(robot, Head::kDown, band); }).field(),
            "rotation.band_bottom_fraction");
  RotationOptions ratio;
  ratio.ratio_test = std::nan("");
  EXPECT_EQ(ThrowsInputError([&] { RotationEstimator(robot, Head::kDown, ratio); }).field(), "rotation.ratio_test");
  RotationOptions thin;
  thin.band_bottom_fraction = 0.02;  // 10 rows
  EXPECT_EQ(ThrowsInputError([&] { RotationEstimator(robot, Head::kDown, thin); }).field(),
            "rotation.band_bottom_fraction");
  RobotParams no_fov = robot;
  no_fov.hfov_deg = 0.0;
  EXPECT_EQ(ThrowsInputError([&] {
              RotationEstimator(no_fov, Head::kDown, OptionsFor(RotationMethod::kSift, ShiftToAngle::kLinear));
            }).field(),
            "hfov_deg");
}

TEST(RotationInputTest, MethodNamesRoundTrip) {
  for (RotationMethod method : kAllMethods) {
    EXPECT_EQ(ParseRotationMethod(RotationMethodName(method), "f.json", "rotation.method"), method);
  }
  const InputError e = ThrowsInputError([] { ParseRotationMethod("brisk", "f.json", "rotation.method"); });
  EXPECT_EQ(e.file(), "f.json");
  EXPECT_EQ(e.field(), "rotation.method");
}

// A lost turn (core/lost_turn.h): two images of one pose, with independent
// sensor noise and JPEG, against images a turn apart. Headings 0 and 60 are
// textured, 180 a nearly plain wall and foam board.
TEST(LostTurnTest, SamePoseWithOtherSensorNoiseIsAnUnchangedView) {
  const RobotParams robot = LoadRobot("rovio-a");
  for (double yaw : {0.0, 60.0, 180.0}) {
    for (Head head : {Head::kDown, Head::kUp}) {
      const cv::Mat& a = LabFrames::Get().Frame(robot, head, yaw, true, 1).image;
      const cv::Mat& b = LabFrames::Get().Frame(robot, head, yaw, true, 2).image;
      EXPECT_GE(TextureCorrelation(a, b), 0.9) << yaw << " " << HeadName(head);
      EXPECT_TRUE(ViewUnchanged(a, b)) << yaw;
    }
  }
}

TEST(LostTurnTest, ATurnOfTwoDegreesOrMoreChangesTheView) {
  const RobotParams robot = LoadRobot("rovio-a");
  for (double yaw : {0.0, 60.0, 180.0}) {
    for (double turn : {2.0, 20.0, -15.0}) {
      const cv::Mat& a = LabFrames::Get().Frame(robot, Head::kDown, yaw, true, 1).image;
      const cv::Mat& b = LabFrames::Get().Frame(robot, Head::kDown, yaw + turn, true, 2).image;
      EXPECT_LT(TextureCorrelation(a, b), 0.85) << yaw << " + " << turn;
      EXPECT_FALSE(ViewUnchanged(a, b)) << yaw << " + " << turn;
    }
  }
  // A blank pair has no texture to compare: not an unchanged view.
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_DOUBLE_EQ(TextureCorrelation(grey, grey), 0.0);
  EXPECT_FALSE(ViewUnchanged(grey, grey));
}

TEST(LostTurnTest, BadInputIsAnInputError) {
  const cv::Mat a(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)), b(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_THROW(TextureCorrelation(a, b), InputError);
  EXPECT_THROW(TextureCorrelation(cv::Mat(), a), InputError);
  LostTurnOptions options;
  options.min_correlation = 1.5;
  try {
    TextureCorrelation(a, a, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "lost_turn.min_correlation");
  }
}

}  // namespace
}  // namespace rovio
