// `rovio calibrate`'s parts and the whole pipeline, against independent
// expectations: rows projected with core's camera model, hand formulas, drawn
// images, and the synthetic world's truth (robot rovio-b, not the default;
// clean and noisy renders, each rendered once per build tree).

#include <gtest/gtest.h>
#include <unistd.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "core/atomic_file.h"
#include "core/base_row_extraction.h"
#include "calib/calibration.h"
#include "calib/floor_model_fit.h"
#include "calib/hfov_calibration.h"
#include "calib/model_comparison.h"
#include "core/camera_model.h"
#include "core/dataset.h"
#include "core/ranging.h"
#include "datasets/synth.h"
#include "tests/command_line_util.h"
#include "tests/dataset_cache.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;
constexpr double kInchM = 0.0254;

// The row of the floor point `distance_m` straight ahead of `head`'s camera,
// projected by core (CameraToRobot + CameraModel::Project).
double CoreRowAhead(const RobotParams& robot, Head head, double distance_m) {
  const HeadPose& pose = robot.head(head);
  const double yaw = DegToRad(pose.yaw_deg);
  const Eigen::Vector3d point(pose.forward_m + distance_m * std::cos(yaw), pose.lateral_m + distance_m * std::sin(yaw),
                              0.0);
  const Eigen::Vector3d camera = CameraToRobot(pose).inverse() * point;
  return CameraModel(robot.camera, robot.width, robot.height).Project(camera).y();
}

// Exact base rows of both heads at these distances (from each camera).
std::vector<FloorObservation> ExactObservations(const RobotParams& robot, const std::vector<double>& distances) {
  std::vector<FloorObservation> out;
  for (Head head : {Head::kDown, Head::kUp}) {
    for (double d : distances) {
      const double v = CoreRowAhead(robot, head, d);
      if (v < robot.height) out.push_back({std::string(HeadName(head)) + "@" + std::to_string(d), head, d, v});
    }
  }
  return out;
}

const std::vector<double> kDistances = {0.2, 0.3, 0.4, 0.5, 0.7, 0.9, 1.2, 1.6, 2.0, 2.6, 3.2};

TEST(FloorModelTest, RowMatchesCoreCameraModel) {
  RobotParams robot = LoadRobot("rovio-b");  // barrel lens, offsets
  robot.down.yaw_deg = 3.0;
  robot.down.roll_deg = -2.0;
  robot.up.roll_deg = 1.5;
  for (Head head : {Head::kDown, Head::kUp}) {
    for (double d : {0.25, 0.6, 1.3, 3.0}) {
      EXPECT_NEAR(FloorRowAheadPx(robot, head, d), CoreRowAhead(robot, head, d), 1e-9) << HeadName(head) << " " << d;
    }
    // The horizon: where a point very far ahead lands.
    const HeadPose& pose = robot.head(head);
    const double yaw = DegToRad(pose.yaw_deg);
    const Eigen::Vector3d far_point =
        CameraToRobot(pose).inverse() * Eigen::Vector3d(1e7 * std::cos(yaw), 1e7 * std::sin(yaw), pose.height_m);
    EXPECT_NEAR(HorizonRowPx(robot, head), CameraModel(robot.camera, 640, 480).Project(far_point).y(), 1e-6);
  }
}

TEST(FloorModelTest, FitRecoversExactGeometry) {
  const RobotParams truth = LoadRobot("rovio-b");
  const std::vector<FloorObservation> rows = ExactObservations(truth, kDistances);
  RobotParams start = truth;  // the lens known; start from the nominal heads
  start.down.height_m = kNominalDownHeightM;
  start.up.height_m = kNominalUpHeightM;
  start.down.pitch_deg = start.up.pitch_deg = 0.0;
  FloorFitOptions lens_known;
  lens_known.fit_focal_length = false;
  lens_known.height_prior_sigma_m = 0.0;  // the rows alone
  const FloorModelFit fit = FitFloorModel(rows, start, lens_known, "rows");
  EXPECT_FALSE(fit.degenerate) << fit.degenerate_reason;
  EXPECT_EQ(fit.parameters, 4);
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(fit.head(head).height_m, truth.head(head).height_m, 1e-7);
    EXPECT_NEAR(fit.head(head).pitch_deg, truth.head(head).pitch_deg, 1e-6);
    EXPECT_NEAR(fit.head(head).horizon_row_px, HorizonRowPx(truth, head), 1e-6);
  }
  EXPECT_LT(fit.rms_px, 1e-6);
  EXPECT_EQ(fit.camera.fy, truth.camera.fy);

  // The focal length shared and fitted too: still exact without noise.
  RobotParams wrong_focal = start;
  wrong_focal.camera.fx *= 0.95;
  wrong_focal.camera.fy *= 0.95;
  FloorFitOptions rows_alone;
  rows_alone.height_prior_sigma_m = 0.0;
  const FloorModelFit all = FitFloorModel(rows, wrong_focal, rows_alone, "rows");
  EXPECT_EQ(all.parameters, 5);
  EXPECT_NEAR(all.camera.fy, truth.camera.fy, 1e-4);
  EXPECT_NEAR(all.camera.fx / all.camera.fy, truth.camera.fx / truth.camera.fy, 1e-12);  // fx/fy kept
  EXPECT_NEAR(all.down.height_m, truth.down.height_m, 1e-7);
  EXPECT_NEAR(all.up.height_m, truth.up.height_m, 1e-7);
  EXPECT_TRUE(std::isfinite(all.fy_stderr_px));

  // Heights held at 3.5 in and 6.0 in: they stay there, the pitches move.
  FloorFitOptions fixed = lens_known;
  fixed.fix_heights = true;
  const FloorModelFit held = FitFloorModel(rows, start, fixed, "rows");
  EXPECT_EQ(held.parameters, 2);
  EXPECT_EQ(held.down.height_m, 3.5 * 0.0254);
  EXPECT_EQ(held.up.height_m, 6.0 * 0.0254);
  EXPECT_TRUE(std::isnan(held.down.height_stderr_m));
  EXPECT_GT(held.rms_px, 0.1);  // rovio-b's heads are not at the nominal heights
}

TEST(FloorModelTest, StandardErrorsMatchTheScatterOfRepeatedFits) {
  // 300 fits of rows with Gaussian noise of 0.3 px: the spread of the fitted
  // heights and pitches is what ceres::Covariance (scaled by the residual
  // variance) says it should be.
  const RobotParams truth = LoadRobot("rovio-a");
  const std::vector<FloorObservation> exact = ExactObservations(truth, kDistances);
  FloorFitOptions options;
  options.fit_focal_length = false;
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> heights, pitches, stderr_heights, stderr_pitches;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<FloorObservation> rows = exact;
    for (FloorObservation& o : rows) o.row_px += noise(random);
    const FloorModelFit fit = FitFloorModel(rows, truth, options, "rows");
    heights.push_back(fit.down.height_m);
    pitches.push_back(fit.down.pitch_deg);
    stderr_heights.push_back(fit.down.height_stderr_m);
    stderr_pitches.push_back(fit.down.pitch_stderr_deg);
  }
  const auto spread = [](const std::vector<double>& v) {
    double mean = 0.0, squares = 0.0;
    for (double x : v) mean += x / v.size();
    for (double x : v) squares += (x - mean) * (x - mean);
    return std::sqrt(squares / (v.size() - 1));
  };
  const auto mean = [](const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m += x / v.size();
    return m;
  };
  EXPECT_NEAR(mean(stderr_heights) / spread(heights), 1.0, 0.15);
  EXPECT_NEAR(mean(stderr_pitches) / spread(pitches), 1.0, 0.15);
  EXPECT_NEAR(mean(heights), truth.down.height_m, 3.0 * spread(heights) / std::sqrt(300.0));
}

TEST(FloorModelTest, PredictedErrorIsTheLevelPinholeDerivative) {
  // A level camera without a lens: v = cy + fy h / d, so a row error of s
  // pixels moves the range by s d^2 / (fy h): the papers' growth with distance.
  RobotParams robot = LoadRobot("rovio-a");
  robot.camera.distortion = {0, 0, 0, 0, 0};
  robot.down.pitch_deg = robot.up.pitch_deg = 0.0;
  const std::vector<FloorObservation> rows = ExactObservations(robot, {0.5, 0.8, 1.0, 1.5, 2.0, 3.0});
  FloorFitOptions options;
  options.fit_focal_length = false;
  options.height_prior_sigma_m = 0.0;  // a prior would keep an uncertainty floor
  const FloorModelFit fit = FitFloorModel(rows, robot, options, "rows");
  const std::vector<RangeErrorPrediction> errors = PredictRangeErrors(fit, robot, Head::kDown, {0.6, 1.83}, 0.5);
  for (const RangeErrorPrediction& e : errors) {
    const double per_px = e.distance_m * e.distance_m / (robot.camera.fy * robot.down.height_m);
    EXPECT_NEAR(e.metres_per_px, per_px, 1e-6 * per_px);
    EXPECT_NEAR(e.pixel_noise_m, 0.5 * per_px, 1e-6 * per_px);
    EXPECT_LT(e.parameters_m, 1e-6);  // exact rows: no parameter uncertainty
  }
}

// Six placements (0.3-1.8 m) of both heads, the papers' calibration.
const std::vector<double> kSixDistances = {0.3, 0.6, 0.9, 1.3, 1.6, 1.8};

TEST(FloorModelTest, HeightPriorsPinTheFocalLengthTheRowsAloneCannot) {
  // The lens known but the focal length free: six placements with 0.5 px of
  // row noise show mostly fy * h. Over 100 noisy sets, the rows alone put fy
  // more than 3 % off in many; with the heights' priors (rovio-b's heads are
  // 3.6 and 4.4 mm from 3.5 in / 6.0 in, within the 5 mm prior) nearly never.
  const RobotParams truth = LoadRobot("rovio-b");
  const std::vector<FloorObservation> exact = ExactObservations(truth, kSixDistances);
  FloorFitOptions rows_alone, with_priors;
  rows_alone.height_prior_sigma_m = 0.0;
  std::mt19937 random(11);
  std::normal_distribution<double> noise(0.0, 0.5);
  int off_alone = 0, off_priors = 0;
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<FloorObservation> rows = exact;
    for (FloorObservation& o : rows) o.row_px += noise(random);
    const FloorModelFit alone = FitFloorModel(rows, truth, rows_alone, "rows");
    const FloorModelFit priors = FitFloorModel(rows, truth, with_priors, "rows");
    off_alone += std::abs(alone.camera.fy / truth.camera.fy - 1.0) > 0.03;
    off_priors += std::abs(priors.camera.fy / truth.camera.fy - 1.0) > 0.03;
    ASSERT_TRUE(priors.priors_used);
    ASSERT_EQ(priors.parameter_info.size(), 5u);
    // The priors add information: every standard error shrinks; fy's leans on them.
    for (const FloorParameterInfo& info : priors.parameter_info) {
      EXPECT_LE(info.stderr_value, info.stderr_data_only * (1 + 1e-9)) << info.name;
    }
    EXPECT_EQ(priors.parameter_info[0].name, "fy_px");
    EXPECT_NE(priors.parameter_info[0].source, "data") << priors.parameter_info[0].data_share;
  }
  EXPECT_GT(off_alone, 20);
  EXPECT_LE(off_priors, 5);
}

TEST(FloorModelTest, WithTheFocalLengthKnownTheHeightsComeFromTheData) {
  // fy fixed (a chessboard, or a field of view given): the rows pin the
  // heights to a fraction of a millimetre, far inside the 5 mm prior.
  const RobotParams truth = LoadRobot("rovio-b");
  std::vector<FloorObservation> rows = ExactObservations(truth, kSixDistances);
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (FloorObservation& o : rows) o.row_px += noise(random);
  FloorFitOptions options;
  options.fit_focal_length = false;
  const FloorModelFit fit = FitFloorModel(rows, truth, options, "rows");
  ASSERT_EQ(fit.parameter_info.size(), 4u);
  for (const FloorParameterInfo& info : fit.parameter_info) {
    EXPECT_EQ(info.source, "data") << info.name << " share " << info.data_share;
  }
  EXPECT_EQ(fit.parameter_info[2].name, "height_down_m");
  EXPECT_EQ(fit.parameter_info[2].prior_sigma, kHeightPriorSigmaM);
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(fit.head(head).height_m, truth.head(head).height_m, 0.002) << HeadName(head);
  }
}

TEST(FloorModelTest, UnmodelledLensWeighsTheRowsFarFromTheCentreLess) {
  // Exact rows through rovio-b's barrel lens (k1 -0.18), fitted without a
  // chessboard: no distortion and the principal point at the image centre, as
  // `calibrate --no-chessboard` starts. The far-off-centre rows' distortion,
  // unmodelled, drags fy down by more than 5 %; weighing each row by the model
  // error a k1 of +-0.15 would make (k1 y^3 fy) keeps it within 3 %.
  const RobotParams truth = LoadRobot("rovio-b");
  std::vector<FloorObservation> rows;
  for (double d : {0.1, 0.15, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.3, 1.6, 2.0, 2.5, 3.0, 3.5}) {
    for (Head head : {Head::kDown, Head::kUp}) {
      const double v = CoreRowAhead(truth, head, d);
      if (v < truth.height - 8) rows.push_back({std::string(HeadName(head)) + std::to_string(d), head, d, v});
    }
  }
  RobotParams nominal = truth;
  nominal.camera.distortion = {0, 0, 0, 0, 0};
  nominal.camera.cx = 319.5;
  nominal.camera.cy = 239.5;
  nominal.camera.fx = nominal.camera.fy = 710.0;
  FloorFitOptions plain, lens_term;
  lens_term.unmodelled_k1_sigma = 0.15;
  const FloorModelFit biased = FitFloorModel(rows, nominal, plain, "rows");
  const FloorModelFit weighed = FitFloorModel(rows, nominal, lens_term, "rows");
  EXPECT_GT(std::abs(biased.camera.fy / truth.camera.fy - 1.0), 0.05) << biased.camera.fy;
  EXPECT_NEAR(weighed.camera.fy / truth.camera.fy, 1.0, 0.03) << weighed.camera.fy;
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(weighed.head(head).height_m, truth.head(head).height_m, 0.005) << HeadName(head);
  }
}

TEST(FloorModelTest, BadPointsAreInputErrorsNamingTheFileAndThePoint) {
  const RobotParams truth = LoadRobot("rovio-a");
  const std::vector<FloorObservation> rows = ExactObservations(truth, {0.3, 0.6, 1.0, 2.0});
  const FloorFitOptions options;  // 5 parameters
  // Fewer points than parameters + 1.
  const std::vector<FloorObservation> five(rows.begin(), rows.begin() + 5);
  InputError e = ThrowsInputError([&] { FitFloorModel(five, truth, options, "pts.csv"); });
  EXPECT_EQ(e.file(), "pts.csv");
  EXPECT_NE(e.problem().find("fewer than the flat-floor fit's 5 parameters + 1"), std::string::npos) << e.what();
  // A head whose points are all at one distance.
  std::vector<FloorObservation> one = rows;
  for (FloorObservation& o : one) {
    if (o.head == Head::kUp) o.distance_m = 1.0;
  }
  e = ThrowsInputError([&] { FitFloorModel(one, truth, options, "pts.csv"); });
  EXPECT_EQ(e.field(), "head up");
  EXPECT_NE(e.problem().find("at one distance"), std::string::npos) << e.what();
  // NaN, infinity.
  std::vector<FloorObservation> nan = rows;
  nan[2].row_px = std::numeric_limits<double>::quiet_NaN();
  e = ThrowsInputError([&] { FitFloorModel(nan, truth, options, "pts.csv"); });
  EXPECT_EQ(e.field(), rows[2].id);
  EXPECT_NE(e.problem().find("NaN or infinite"), std::string::npos);
  nan[2].row_px = rows[2].row_px;
  nan[3].distance_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ThrowsInputError([&] { FitFloorModel(nan, truth, options, "pts.csv"); }).field(), rows[3].id);
  // A row that does not grow as the distance shrinks.
  std::vector<FloorObservation> swapped = rows;
  std::swap(swapped[0].row_px, swapped[1].row_px);  // 0.3 m and 0.6 m of the down head
  e = ThrowsInputError([&] { FitFloorModel(swapped, truth, options, "pts.csv"); });
  EXPECT_NE(e.problem().find("rows must grow as the distance shrinks"), std::string::npos) << e.what();
  // One head only.
  std::vector<FloorObservation> down_only;
  for (const FloorObservation& o : ExactObservations(truth, kDistances)) {
    if (o.head == Head::kDown) down_only.push_back(o);
  }
  EXPECT_EQ(ThrowsInputError([&] { FitFloorModel(down_only, truth, options, "pts.csv"); }).field(), "head up");
}

TEST(FloorModelTest, OrderBreakingRowIsTheOneFound) {
  std::vector<FloorObservation> rows = ExactObservations(LoadRobot("rovio-a"), kDistances);
  rows[4].row_px = 130.0;  // a far edge taken for the base of a near obstacle
  const std::vector<std::string> found = OrderBreakingObservations(rows);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0], rows[4].id);
  EXPECT_TRUE(OrderBreakingObservations(ExactObservations(LoadRobot("rovio-a"), kDistances)).empty());
}

// ---------------------------------------------------------------------------
// Base rows of drawn images.

cv::Mat Bands(const std::vector<std::pair<int, cv::Scalar>>& rows_from) {
  cv::Mat image(480, 640, CV_8UC3);
  for (size_t i = 0; i < rows_from.size(); ++i) {
    const int top = rows_from[i].first, bottom = i + 1 < rows_from.size() ? rows_from[i + 1].first : 480;
    image(cv::Range(top, bottom), cv::Range::all()).setTo(rows_from[i].second);
  }
  return image;
}

TEST(BaseRowTest, StepBetweenFaceAndFloorIsTheBase) {
  // A white face above row 250, grey-blue carpet below: the floor ends between
  // rows 249 and 250, i.e. at 249.5.
  const BaseRow base = ExtractBaseRow(Bands({{0, {235, 235, 235}}, {250, {150, 110, 100}}}), 319.5);
  ASSERT_TRUE(base.ok) << base.reason;
  EXPECT_NEAR(base.row_px, 249.5, 0.5);
  EXPECT_EQ(base.edge_fraction, 1.0);
  // The step is 124 grey levels; the smoothing spreads it over a few rows.
  EXPECT_GT(base.contrast_grey, 20.0);
  EXPECT_LT(base.contrast_grey, 124.0);
}

TEST(BaseRowTest, FramesWithoutACleanBaseAreRejectedWithTheReason) {
  // No edge at all.
  BaseRow base = ExtractBaseRow(Bands({{0, {150, 110, 100}}}), 319.5);
  EXPECT_FALSE(base.ok);
  EXPECT_NE(base.reason.find("only 0 of the 65 central columns"), std::string::npos) << base.reason;
  // The face runs out at the bottom of the image.
  base = ExtractBaseRow(Bands({{0, {235, 235, 235}}, {476, {150, 110, 100}}}), 319.5);
  EXPECT_FALSE(base.ok);
  EXPECT_NE(base.reason.find("bottom of the image"), std::string::npos) << base.reason;
  // A box's top against a dark wall, its base on carpet of the same grey level
  // (brown 119, blue-grey 115): the lowest edge has the box below it.
  base = ExtractBaseRow(Bands({{0, {40, 40, 40}}, {150, {60, 110, 160}}, {330, {170, 115, 95}}}), 319.5);
  EXPECT_FALSE(base.ok);
  EXPECT_NE(base.reason.find("not the floor"), std::string::npos) << base.reason;
  // A ragged edge: the face's base zigzags by 12 px across the central columns.
  cv::Mat ragged = Bands({{0, {235, 235, 235}}});
  for (int u = 0; u < 640; ++u) {
    const int top = 250 + ((u / 4) % 2) * 12;
    ragged(cv::Range(top, 480), cv::Range(u, u + 1)).setTo(cv::Scalar(150, 110, 100));
  }
  base = ExtractBaseRow(ragged, 319.5);
  EXPECT_FALSE(base.ok);
  EXPECT_NE(base.reason.find("spread"), std::string::npos) << base.reason;
}

TEST(BaseRowTest, ASlopingBaseIsALineNotASpread) {
  // The face's base runs from row 248 at column 0 to row 280 at column 639
  // (0.05 rows per column: an obstacle a little askew): across the central 65
  // columns the rows differ by 3.2 px, yet they are one straight base, whose
  // row at the centre column is 248 + 0.05 * 319.5 = 263.98 (the floor starts
  // half a row below the drawn line).
  cv::Mat image = Bands({{0, {235, 235, 235}}});
  const double slope = 32.0 / 639.0;
  for (int u = 0; u < 640; ++u) {
    const int top = static_cast<int>(std::lround(248.0 + slope * u));
    image(cv::Range(top, 480), cv::Range(u, u + 1)).setTo(cv::Scalar(150, 110, 100));
  }
  const BaseRow base = ExtractBaseRow(image, 319.5);
  ASSERT_TRUE(base.ok) << base.reason;
  EXPECT_NEAR(base.slope, slope, 0.01);
  EXPECT_NEAR(base.row_px, 248.0 + slope * 319.5 - 0.5, 0.6);
  // Steeper than a face square ahead can be: rejected, saying so.
  cv::Mat steep = Bands({{0, {235, 235, 235}}});
  for (int u = 0; u < 640; ++u) {
    const int top = static_cast<int>(std::lround(100.0 + 0.25 * u));
    steep(cv::Range(top, 480), cv::Range(u, u + 1)).setTo(cv::Scalar(150, 110, 100));
  }
  const BaseRow tilted = ExtractBaseRow(steep, 319.5);
  EXPECT_FALSE(tilted.ok);
  EXPECT_NE(tilted.reason.find("slopes"), std::string::npos) << tilted.reason;
}

// ---------------------------------------------------------------------------
// Field of view.

TEST(HfovTest, ClosedTurnShiftsAddUpToThreeHundredSixtyDegrees) {
  // 18 turns of 240 px in a 640 px image: 360 deg = 4320 px, 6.75 px per degree.
  EXPECT_NEAR(HfovFromClosedTurn(std::vector<double>(18, 240.0), 640, "m").hfov_deg, 640.0 / 12.0, 1e-12);
  // Lost turns (0 px) and a clockwise scan change nothing but the sign.
  std::vector<double> shifts(19, -240.0);
  shifts[5] = 0.0;
  EXPECT_NEAR(HfovFromClosedTurn(shifts, 640, "m").hfov_deg, 640.0 / 12.0, 1e-12);
  EXPECT_EQ(ThrowsInputError([] { HfovFromClosedTurn({240.0}, 640, "m.json"); }).file(), "m.json");
  EXPECT_NE(ThrowsInputError([] { HfovFromClosedTurn({240.0, NAN}, 640, "m"); }).problem().find("NaN"),
            std::string::npos);
  EXPECT_NE(ThrowsInputError([] { HfovFromClosedTurn({0.0, 0.0}, 640, "m"); }).problem().find("0 px"),
            std::string::npos);
  EXPECT_NEAR(HfovFromFocalLength(320.0, 640).hfov_deg, 90.0, 1e-12);
  EXPECT_EQ(ThrowsInputError([] { HfovFromUser(200.0, "--hfov-deg"); }).field(), "--hfov-deg");
}

// A room with a ring of 18 boxes of different materials all round, so that
// every turn of the scan sees features; one station of 18 turns of 20 deg.
Json RingWorld() {
  Json objects = Json::array();
  objects.push_back({{"type", "room"}, {"x_m", {-3.5, 3.5}}, {"y_m", {-3.5, 3.5}}, {"height_m", 2.4},
                     {"material", "wall_paint"}});
  const char* materials[] = {"wood", "fabric_red", "cardboard", "metal", "plastic", "cardboard_dark"};
  for (int i = 0; i < 18; ++i) {
    const double a = 2.0 * kPi * (i + 0.5) / 18.0;
    objects.push_back({{"type", "box"},
                       {"center", {2.4 * std::cos(a), 2.4 * std::sin(a)}},
                       {"size_m", {0.4, 0.5, 0.9 + 0.25 * (i % 4)}},
                       {"yaw_deg", RadToDeg(a)},
                       {"material", materials[i % 6]}});
  }
  return {{"format", "rovio-scene"}, {"version", 1},          {"name", "ring"},
          {"floor", {{"material", "carpet"}}}, {"scan", {{"step_deg", 20}}}, {"objects", objects}};
}

// The ring room rendered clean for rovio-b with `sets`, cached under `key`.
// Each key has its own scene file: the tests run in parallel processes.
std::string RingDataset(const std::string& key, const std::set<std::string>& sets) {
  const fs::path scene = TestDatasetRoot() / (key + ".scene.json");
  fs::create_directories(scene.parent_path());
  WriteFileAtomic(scene.string(), RingWorld().dump(1));
  SynthOptions options;
  options.world = scene.string();
  options.robot = "rovio-b";
  options.sets = sets;
  options.clean = true;
  options.threads = 2;
  return CachedDataset(key, options);
}

TEST(HfovTest, ScanSelfCalibrationMakesThePapersLinearRuleMeasureTheTurns) {
  const Dataset dataset = LoadDataset(RingDataset("calib-ring-rovio-b-clean", {"scan"}));
  ASSERT_TRUE(HasClosedScanTurn(dataset));
  const RobotParams truth = LoadRobotParams(dataset.PathOf(*dataset.truth_params));
  const HfovCalibration hfov = HfovFromScan(dataset, truth);
  ASSERT_EQ(hfov.turns.size(), 18u);
  // Each turn by the linear rule with this field of view, against the truth.
  std::map<int, double> yaw_of_step;
  for (const Frame* f : dataset.FramesOfSet("scan")) yaw_of_step[*f->step] = f->pose_truth->yaw_deg;
  double worst = 0.0;
  for (size_t k = 0; k < hfov.turns.size(); ++k) {
    double truth_turn = yaw_of_step[(k + 1) % 18] - yaw_of_step[k];
    truth_turn = std::remainder(truth_turn, 360.0);  // the last turn closes the circle
    const double measured = hfov.turns[k].shift_px * hfov.hfov_deg / truth.width;
    worst = std::max(worst, std::abs(measured - truth_turn));
  }
  EXPECT_LT(worst, 1.0) << "hfov " << hfov.hfov_deg;
  // The linear rule's field of view is near the pinhole's 2 atan(w / 2 fx),
  // not equal to it: pixels per degree grow off-centre.
  EXPECT_NEAR(hfov.hfov_deg, truth.hfov_deg, 0.03 * truth.hfov_deg);
}

TEST(HfovTest, AScanThatClosesItsTurnFixesTheFocalLengthWithoutAChessboard) {
  // The ring room with a calibration set too: no chessboard, no --hfov-deg,
  // so the scan's self-calibrated field of view is measured first and fixes
  // fx; the file's hfov_deg and fx agree.
  const std::string dir = RingDataset("calib-ring-calibration-rovio-b-clean", {"calibration", "scan"});
  const RobotParams truth = LoadRobotParams(dir + "/robot_truth.params.json");
  const CalibrationResult r = Calibrate(dir);
  ASSERT_EQ(r.hfov.source, HfovSource::kScan) << r.hfov.detail;
  EXPECT_EQ(r.focal_source, "field of view (scan)");
  EXPECT_FALSE(r.floor.focal_fitted);
  EXPECT_NEAR(r.params.camera.fx, 0.5 * truth.width / std::tan(DegToRad(0.5 * r.hfov.hfov_deg)), 1e-9);
  EXPECT_NEAR(r.params.hfov_deg, r.hfov.hfov_deg, 1e-9);
  EXPECT_NEAR(r.params.camera.fy / truth.camera.fy, 1.0, 0.03);
}

// ---------------------------------------------------------------------------
// Model comparison on exact rows.

TEST(ModelComparisonTest, ExactRowsCrossValidateToZeroForTheGeometricModels) {
  const RobotParams truth = LoadRobot("rovio-b");
  std::vector<DistanceSample> samples;
  const double up_ahead = truth.up.forward_m - truth.down.forward_m;
  int group = 0;
  for (double d : {0.35, 0.45, 0.55, 0.7, 0.85, 1.0, 1.2, 1.45, 1.7, 2.0, 2.4, 2.8}) {
    DistanceSample s;
    s.group = group++;
    s.down = FloorObservation{"d" + std::to_string(d), Head::kDown, d, CoreRowAhead(truth, Head::kDown, d)};
    s.up = FloorObservation{"u" + std::to_string(d), Head::kUp, d - up_ahead,
                            CoreRowAhead(truth, Head::kUp, d - up_ahead)};
    s.pair_up_row_px = s.up->row_px;
    samples.push_back(s);
  }
  ComparisonOptions options;
  options.floor.fit_focal_length = false;
  options.floor.height_prior_sigma_m = 0.0;  // exact rows need no prior
  const ModelComparison cv =
      CrossValidate(samples, truth, options, BandsWithEdges({0.6, 1.2, 1.8}), "rows");
  EXPECT_EQ(cv.folds, 12);
  EXPECT_EQ(cv.failed_folds, 0);
  for (const RangePrediction& p : cv.predictions) {
    if (p.model.find(':') != std::string::npos) continue;  // curves are approximations
    EXPECT_LT(std::abs(p.error_m), 1e-6) << p.model << " at " << p.distance_m;
  }
  std::vector<std::string> names;
  for (const RangeModel& m : AllRangeModels()) names.push_back(m.Name());
  const auto scale = [](double d) { return d * d; };
  for (const std::string& chosen : ChooseModelsPerBand(cv, names, scale)) {
    EXPECT_EQ(chosen.find(':'), std::string::npos) << chosen;  // a geometric model wins every band
  }
  // Every model was compared in every band.
  for (const auto& band : cv.scores) EXPECT_EQ(band.size(), names.size());
}

// ---------------------------------------------------------------------------
// The whole pipeline on rendered calibration and chessboard sets.

struct RenderCase {
  const char* name;
  bool clean;
};

class CalibrationPipelineTest : public ::testing::TestWithParam<RenderCase> {
 public:
  static std::string NoisyDatasetDir() { return DatasetDir(false); }

 protected:
  static std::string DatasetDir(bool clean) {
    SynthOptions options;
    options.robot = "rovio-b";
    options.sets = {"calibration", "chessboard"};
    options.clean = clean;
    options.threads = 2;
    return CachedDataset(clean ? "calib-rovio-b-clean" : "calib-rovio-b-noisy", options);
  }
};

TEST_P(CalibrationPipelineTest, RecoversRobotBAndRangesTheTestSplitBetterThanThePapers) {
  const std::string dir = DatasetDir(GetParam().clean);
  const CalibrationResult r = Calibrate(dir);
  const RobotParams truth = LoadRobotParams(dir + "/robot_truth.params.json");
  ASSERT_EQ(truth.robot, "rovio-b");

  // fy within 1 %, horizon rows within 1 px, heights within 5 mm.
  EXPECT_NEAR(r.params.camera.fy / truth.camera.fy, 1.0, 0.01);
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(HorizonRowPx(r.params, head), HorizonRowPx(truth, head), 1.0) << HeadName(head);
    EXPECT_NEAR(r.params.head(head).height_m, truth.head(head).height_m, 0.005) << HeadName(head);
    // The stated uncertainty covers the error (3 sigma, or 0.2 px / 1 mm of
    // model error the noise-only covariance cannot know about).
    const FloorHeadFit& fit = r.floor.head(head);
    EXPECT_LT(std::abs(fit.height_m - truth.head(head).height_m), std::max(3 * fit.height_stderr_m, 0.001));
  }

  // Graded apart from the pipeline's own scores: the true floor pixel of a
  // point straight ahead (the truth robot's camera model, lens included),
  // ranged with the fitted parameters' flat floor, must come back within the
  // first paper's targets: 1 in (0.0254 m) under 2 ft, 2 in (0.0508 m) at 3-4 ft.
  for (Head head : {Head::kDown, Head::kUp}) {
    const HeadPose& pose = truth.head(head);
    const FlatFloorRanging fitted_floor(r.params, head);
    for (double d : {0.35, 0.45, 0.55, 0.9, 1.0, 1.2}) {
      const Eigen::Vector3d camera =
          CameraToRobot(pose).inverse() * Eigen::Vector3d(pose.forward_m + d, pose.lateral_m, 0.0);
      const Eigen::Vector2d pixel = CameraModel(truth.camera, truth.width, truth.height).Project(camera);
      if (!(pixel.y() < truth.height - 1)) continue;  // below the image
      EXPECT_NEAR(fitted_floor.RangeM(pixel.x(), pixel.y()), d, d < 0.61 ? 0.0254 : 0.0508)
          << HeadName(head) << " at " << d << " m";
    }
  }

  // The test split, ranged the runtime's way, against the papers' figures, in
  // every band the calibration distances cover (0.40, 0.90 and 1.80 m boards).
  ASSERT_EQ(r.paper_bands.size(), 3u);
  for (size_t b = 0; b < r.paper_bands.size(); ++b) {
    const PaperBand& band = r.paper_bands[b];
    ASSERT_TRUE(r.test_scores[b].count("runtime")) << band.label;
    const BandScore& score = r.test_scores[b].at("runtime");
    EXPECT_GE(score.count, 1) << band.label;
    EXPECT_LT(score.max_abs_m, band.target_in * kInchM) << band.label;
    EXPECT_LT(score.max_abs_m, band.paper_low_in * kInchM) << band.label;
  }

  // Rejected frames say why; the box frames' faint bases are among them.
  EXPECT_FALSE(r.rejected.empty());
  for (const RejectedFrame& f : r.rejected) EXPECT_FALSE(f.reason.empty()) << f.id;

  // The parameter file is what the runtime reads: bands, curves, tables.
  const fs::path out = fs::temp_directory_path() / ("rovio_calibration_test_" + std::to_string(getpid()) +
                                                     (GetParam().clean ? "_clean" : "_noisy"));
  fs::remove_all(out);
  fs::create_directories(out);
  WriteCalibration(r, (out / "p.json").string(), (out / "report").string());
  const RobotParams loaded = LoadRobotParams((out / "p.json").string());
  const RangingSection section = LoadRangingSection(loaded, (out / "p.json").string());
  ASSERT_FALSE(section.bands.empty());
  EXPECT_EQ(section.bands.front().from_m, 0.0);
  EXPECT_FALSE(section.curves.empty());
  EXPECT_FALSE(section.expected_error_m.empty());
  ColumnRanger ranger(loaded, section);
  const std::vector<double> rows(loaded.width, 200.0);
  for (const RangingBand& band : section.bands) EXPECT_NO_THROW(ranger.Range(band.method, rows, rows));
  EXPECT_EQ(loaded.sections.at("source").at("tool"), "rovio calibrate");
  const Json report = ReadJsonFile((out / "report/calibration.json").string());
  for (const char* key : {"lens", "floor_fit", "curves", "cross_validation", "rejected_frames", "papers",
                          "test_split", "predicted_error_m"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  // The report for people (calib/calibration_report.h): the test split against the papers' figures.
  const std::string markdown = ReadText(out / "report/report.md");
  for (const PaperBand& band : r.paper_bands) {
    EXPECT_NE(markdown.find("test split " + band.label + ": max error "), std::string::npos) << band.label;
  }
  EXPECT_NE(markdown.find("(paper 1-2 in, target < 1 in)"), std::string::npos) << markdown;
  EXPECT_TRUE(fs::exists(out / "report/report.html"));
  EXPECT_TRUE(fs::exists(out / "report/figures/base_rows.svg"));
  EXPECT_TRUE(fs::exists(out / "report/tables/truth.csv"));
  fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(RobotB, CalibrationPipelineTest,
                         ::testing::Values(RenderCase{"clean", true}, RenderCase{"noisy", false}),
                         [](const ::testing::TestParamInfo<RenderCase>& info) { return info.param.name; });

// The papers' way: six placements, no chessboard. The noisy rovio-b set's
// placements at 0.3-1.8 m train; its other placements in 0.25-2.0 m are the
// test split. A copy in a temporary folder.
std::string SixPlacementDataset(const std::string& name) {
  const std::string source = CalibrationPipelineTest::NoisyDatasetDir();
  Dataset dataset = LoadDataset(source);
  const fs::path out = fs::temp_directory_path() / ("rovio_six_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(out);
  fs::create_directories(out / "images");
  std::map<int, double> down_distance;  // per placement (step)
  for (const Frame* frame : dataset.FramesOfSet("calibration")) {
    if (frame->head == Head::kDown) down_distance[*frame->step] = *frame->distance_m;
  }
  std::vector<Frame> kept;
  for (const Frame* calibration : dataset.FramesOfSet("calibration")) {
    Frame frame = *calibration;
    const double d = down_distance.at(*frame.step);
    const bool train = std::any_of(kSixDistances.begin(), kSixDistances.end(),
                                   [&](double x) { return std::abs(x - d) < 1e-6; });
    if (!train && (d < 0.25 || d > 2.0)) continue;
    frame.split = train ? "train" : "test";
    frame.truth_columns.reset();
    fs::copy_file(fs::path(source) / frame.image, out / frame.image);
    kept.push_back(frame);
  }
  fs::copy_file(fs::path(source) / *dataset.truth_params, out / *dataset.truth_params);
  dataset.frames = kept;
  dataset.dir = out.string();
  SaveManifest(dataset);
  return out.string();
}

// Where the unmodelled lens moves the horizon: its distorted row against the
// pinhole's, both through the true principal point and focal length.
double LensShiftAtHorizonPx(const RobotParams& truth, Head head) {
  RobotParams pinhole = truth;
  pinhole.camera.distortion = {0, 0, 0, 0, 0};
  return std::abs(HorizonRowPx(truth, head) - HorizonRowPx(pinhole, head));
}

TEST(SixPlacementCalibrationTest, TheFieldOfViewGivenFixesTheFocalLength) {
  const std::string dir = SixPlacementDataset("hfov");
  const RobotParams truth = LoadRobotParams(dir + "/robot_truth.params.json");
  CalibrationOptions options;
  options.use_chessboard = false;
  options.hfov_deg = truth.hfov_deg;  // measured by hand, as the papers did (48.5 deg for theirs)
  const CalibrationResult r = Calibrate(dir, options);
  // fx is the field of view's, and the file's hfov_deg agrees with it.
  EXPECT_NEAR(r.params.camera.fx, 0.5 * truth.width / std::tan(DegToRad(0.5 * truth.hfov_deg)), 1e-9);
  EXPECT_NEAR(r.params.hfov_deg, truth.hfov_deg, 1e-9);
  EXPECT_EQ(r.params.camera.fy, r.params.camera.fx);  // square pixels without a chessboard
  EXPECT_EQ(r.focal_source, "field of view (user)");
  EXPECT_NEAR(r.params.camera.fy / truth.camera.fy, 1.0, 0.02);
  for (Head head : {Head::kDown, Head::kUp}) {
    EXPECT_NEAR(r.params.head(head).height_m, truth.head(head).height_m, 0.005) << HeadName(head);
    EXPECT_NEAR(HorizonRowPx(r.params, head), HorizonRowPx(truth, head), 1.0) << HeadName(head);  // the issue's goal
  }
  std::cout << "[measured] six placements, hfov given: fy " << r.params.camera.fy << " (true " << truth.camera.fy
            << "), heights " << r.params.down.height_m * 1000 << " / " << r.params.up.height_m * 1000
            << " mm, horizons " << HorizonRowPx(r.params, Head::kDown) - HorizonRowPx(truth, Head::kDown) << " / "
            << HorizonRowPx(r.params, Head::kUp) - HorizonRowPx(truth, Head::kUp) << " px (lens at the horizon "
            << LensShiftAtHorizonPx(truth, Head::kDown) << " / " << LensShiftAtHorizonPx(truth, Head::kUp)
            << " px), " << r.rejected.size() << " rejected\n";
  fs::remove_all(dir);
}

TEST(SixPlacementCalibrationTest, NothingGivenThePriorsKeepTheFocalLengthClose) {
  const std::string dir = SixPlacementDataset("priors");
  const RobotParams truth = LoadRobotParams(dir + "/robot_truth.params.json");
  CalibrationOptions options;
  options.use_chessboard = false;
  const CalibrationResult r = Calibrate(dir, options);
  EXPECT_EQ(r.focal_source, "floor fit");
  EXPECT_NEAR(r.params.camera.fy / truth.camera.fy, 1.0, 0.03);
  EXPECT_NEAR(r.params.hfov_deg, PinholeHfovDeg(r.params.camera.fx, r.params.width), 1e-9);
  // The report says what leaned on the priors: fy, through the heights.
  const Json pinned = r.report.at("floor_fit").at("parameters");
  ASSERT_FALSE(pinned.empty());
  EXPECT_EQ(pinned[0].at("name"), "fy_px");
  EXPECT_NE(pinned[0].at("source"), "data");
  // The rows alone (no priors, the lens's distortion unweighed), as before:
  // the held-out placements range no better.
  CalibrationOptions rows_alone = options;
  rows_alone.height_prior_sigma_m = 0.0;
  rows_alone.unmodelled_k1_sigma = 0.0;
  const CalibrationResult old = Calibrate(dir, rows_alone);
  ASSERT_EQ(r.test_scores.size(), old.test_scores.size());
  double rms = 0.0, old_rms = 0.0;
  int count = 0;
  for (size_t b = 0; b < r.test_scores.size(); ++b) {
    if (!r.test_scores[b].count("runtime") || !old.test_scores[b].count("runtime")) continue;
    const BandScore& now = r.test_scores[b].at("runtime");
    const BandScore& before = old.test_scores[b].at("runtime");
    rms += now.rms_m * now.rms_m * now.count;
    old_rms += before.rms_m * before.rms_m * before.count;
    count += now.count;
  }
  ASSERT_GT(count, 4);
  rms = std::sqrt(rms / count);
  old_rms = std::sqrt(old_rms / count);
  EXPECT_LE(rms, old_rms * 1.05 + 0.001);
  std::cout << "[measured] six placements, nothing given: fy " << r.params.camera.fy << " (rows alone "
            << old.params.camera.fy << ", true " << truth.camera.fy << "); held-out RMS " << rms * 1000
            << " mm (rows alone " << old_rms * 1000 << " mm) over " << count << " placements\n";
  fs::remove_all(dir);
}


}  // namespace
}  // namespace rovio
