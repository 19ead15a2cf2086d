// Ranging (rows to metres), bearings, segments and fusion, checked against
// geometry worked out by hand, the renderer's exact column truth, and the
// papers' formulas.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/bearing.h"
#include "core/ranging.h"
#include "core/segments.h"
#include "datasets/renderer.h"
#include "datasets/scene.h"
#include "datasets/synth.h"
#include "tests/render_test_util.h"
#include "tests/test_util.h"

namespace rovio {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A 640x480 pinhole with no distortion and both heads square ahead, no offsets.
RobotParams SimpleRobot(double pitch_down_deg, double pitch_up_deg) {
  RobotParams robot;
  robot.robot = "simple";
  robot.camera.fx = 700.0;
  robot.camera.fy = 690.0;
  robot.camera.cx = 321.0;
  robot.camera.cy = 238.0;
  robot.down = {0.0889, pitch_down_deg, 0.04, 0.0, 0.0, 0.0};
  robot.up = {0.1524, pitch_up_deg, 0.04, 0.0, 0.0, 0.0};
  robot.hfov_deg = 48.5;
  return robot;
}

RobotParams RobotWithLens(const std::string& name, bool distortion) {
  RobotParams robot = LoadRobot(name);
  if (!distortion) robot.camera.distortion = {0, 0, 0, 0, 0};
  return robot;
}

// ---------------------------------------------------------------------------
// a. Flat floor against hand geometry.

TEST(FlatFloorTest, LevelCameraIsThePinholeFormula) {
  const RobotParams robot = SimpleRobot(0.0, 0.0);
  const FlatFloorRanging ranging(robot, Head::kDown);
  const double h = robot.down.height_m, fx = robot.camera.fx, fy = robot.camera.fy;
  const double cx = robot.camera.cx, cy = robot.camera.cy;
  for (double v : {cy + 5.0, cy + 20.5, cy + 100.0, 479.0}) {
    // Straight ahead: d = h fy / (v - cy).
    EXPECT_NEAR(ranging.RangeM(cx, v), h * fy / (v - cy), 1e-9) << v;
    // Off centre: forward X = h fy / (v - cy) is the same, lateral Y = -(u - cx) X / fx.
    for (double u : {0.0, 100.0, 639.0}) {
      const double forward = h * fy / (v - cy), lateral = -(u - cx) * forward / fx;
      EXPECT_NEAR(ranging.RangeM(u, v), std::hypot(forward, lateral), 1e-9) << u << " " << v;
    }
  }
}

TEST(FlatFloorTest, PitchedCameraIsTheTiltedFormula) {
  for (double pitch_deg : {9.0, -3.0, 25.0}) {
    const RobotParams robot = SimpleRobot(pitch_deg, 0.0);
    const FlatFloorRanging ranging(robot, Head::kDown);
    const double h = robot.down.height_m, p = pitch_deg * kDegree;
    for (double v : {200.0, 240.0, 300.0, 470.0}) {
      const double angle = p + std::atan((v - robot.camera.cy) / robot.camera.fy);
      if (angle <= 0.0) continue;
      // d = h / tan(p + atan((v - cy) / fy)).
      EXPECT_NEAR(ranging.RangeM(robot.camera.cx, v), h / std::tan(angle), 1e-9) << pitch_deg << " " << v;
    }
  }
}

TEST(FlatFloorTest, AtOrAboveTheHorizonThereIsNoRange) {
  const RobotParams robot = SimpleRobot(0.0, 0.0);
  const FlatFloorRanging ranging(robot, Head::kDown);
  EXPECT_TRUE(std::isnan(ranging.RangeM(300.0, robot.camera.cy)));
  EXPECT_TRUE(std::isnan(ranging.RangeM(300.0, robot.camera.cy - 10.0)));
  EXPECT_TRUE(std::isnan(ranging.RangeM(300.0, kNaN)));
  EXPECT_TRUE(std::isnan(ranging.RangeSlopeMPerPx(300.0, robot.camera.cy - 10.0)));
}

TEST(FlatFloorTest, SlopeIsTheHandDerivative) {
  {
    const RobotParams robot = SimpleRobot(0.0, 0.0);
    const FlatFloorRanging ranging(robot, Head::kDown);
    const double h = robot.down.height_m, fy = robot.camera.fy, cy = robot.camera.cy;
    for (double v : {250.0, 300.0, 470.0}) {
      // d = h fy / (v - cy)  =>  dd/dv = -h fy / (v - cy)^2 = -d^2 / (h fy).
      EXPECT_NEAR(ranging.RangeSlopeMPerPx(robot.camera.cx, v), -h * fy / ((v - cy) * (v - cy)), 1e-8) << v;
    }
  }
  {
    const RobotParams robot = SimpleRobot(9.0, 0.0);
    const FlatFloorRanging ranging(robot, Head::kDown);
    const double h = robot.down.height_m, fy = robot.camera.fy, p = 9.0 * kDegree;
    for (double v : {220.0, 300.0, 470.0}) {
      // d = h cot(p + atan(y)), y = (v - cy) / fy  =>  dd/dv = -h / sin^2(p + atan y) / (1 + y^2) / fy.
      const double y = (v - robot.camera.cy) / fy, s = std::sin(p + std::atan(y));
      EXPECT_NEAR(ranging.RangeSlopeMPerPx(robot.camera.cx, v), -h / (s * s) / (1.0 + y * y) / fy, 1e-8) << v;
    }
  }
}

TEST(FlatFloorTest, SlopeFollowsTheRangeThroughTheLens) {
  const RobotParams robot = RobotWithLens("rovio-b", true);
  const FlatFloorRanging ranging(robot, Head::kDown);
  for (double u : {5.0, 320.0, 630.0}) {
    for (double v : {200.0, 300.0, 475.0}) {
      const double central = ranging.RangeM(u, v + 0.25) - ranging.RangeM(u, v - 0.25);  // over 0.5 px
      EXPECT_NEAR(ranging.RangeSlopeMPerPx(u, v), central / 0.5, 1e-4 * std::abs(central / 0.5)) << u << " " << v;
    }
  }
  std::vector<double> rows(robot.width, kNaN);
  rows[10] = 300.0;
  const std::vector<double> slopes = ranging.ColumnSlopesMPerPx(rows);
  EXPECT_NEAR(slopes[10], ranging.RangeSlopeMPerPx(10.0, 300.0), 1e-12);
  EXPECT_TRUE(std::isnan(slopes[11]));
}

TEST(FlatFloorTest, WrongColumnCountIsAnInputError) {
  const FlatFloorRanging ranging(SimpleRobot(9.0, 0.0), Head::kDown);
  const InputError e = ThrowsInputError([&] { ranging.ColumnRangesM(std::vector<double>(320, 300.0)); });
  EXPECT_EQ(e.field(), "rows_px");
  EXPECT_NE(std::string(e.what()).find("640"), std::string::npos) << e.what();
}

// ---------------------------------------------------------------------------
// a. Flat floor and exact bearings against the renderer's column truth.

struct LabCase {
  const char* robot;
  bool distortion;
  Head head;
};

// The lab world with plain materials: the column truth is pure geometry, and
// plain surfaces spare the texture synthesis (about a second per process).
Renderer& PlainLab() {
  static Renderer* renderer = [] {
    Scene scene = LoadWorld("lab");
    for (Material& material : scene.materials) {
      if (!material.is_chessboard) material.texture = "plain";
    }
    PrepareSceneTextures(scene, 1);
    return new Renderer(std::move(scene));
  }();
  return *renderer;
}

class LabColumnTruthTest : public ::testing::TestWithParam<LabCase> {};

TEST_P(LabColumnTruthTest, RangesAndBearingsMatchTheTruth) {
  const LabCase c = GetParam();
  const RobotParams robot = RobotWithLens(c.robot, c.distortion);
  const FlatFloorRanging ranging(robot, c.head);
  const BearingModel bearing(robot, c.head, BearingMode::kExact);
  int checked = 0, silhouettes = 0;
  // Facing the foam panel and the -x wall, the -y wall past the trash can, and
  // the +y wall behind boxes and the paper tube: obstacles within 1.5 m in most columns.
  for (const Pose2D& pose : {Pose2D{0.0, 0.0, 3.0}, Pose2D{0.6, -0.8, -1.7}, Pose2D{2.6, 0.6, 1.4}}) {
    const RenderedFrame frame = PlainLab().Render(robot, c.head, pose, FrameLight{}, CleanRenderOptions(), 1);
    const ColumnTruth& truth = frame.truth;
    const std::vector<double> ranges = ranging.ColumnRangesM(truth.row_px);
    const std::vector<double> bearings = bearing.ColumnBearingsRad(truth.row_px);
    for (int u = 1; u + 1 < robot.width; ++u) {
      if (!std::isfinite(truth.range_m[u]) || truth.range_m[u] > 1.5) continue;
      // Where the floor ends at an object's side silhouette (the row jumps
      // between neighbours) the floor beside the object is cut by a nearly
      // vertical image edge; the truth's range there is the object's, not the
      // floor's at row_px. Only floor-contact columns compare.
      if (std::abs(truth.row_px[u - 1] - truth.row_px[u]) > 2.0 || std::abs(truth.row_px[u + 1] - truth.row_px[u]) > 2.0) {
        ++silhouettes;
        continue;
      }
      ++checked;
      // Required: 0.5 % and 0.05 deg. Model and truth are the same geometry, so
      // far tighter holds; 0.01 % still catches a half-pixel slip at 0.3 m.
      ASSERT_NEAR(ranges[u], truth.range_m[u], 1e-4 * truth.range_m[u]) << "column " << u << " pose " << pose.x_m;
      ASSERT_NEAR(bearings[u] / kDegree, truth.bearing_deg[u], 0.001) << "column " << u << " pose " << pose.x_m;
    }
  }
  EXPECT_GT(checked, 1500) << "too few columns with an obstacle within 1.5 m";
  EXPECT_LT(silhouettes, 30);
}

INSTANTIATE_TEST_SUITE_P(Robots, LabColumnTruthTest,
                         ::testing::Values(LabCase{"rovio-a", false, Head::kDown}, LabCase{"rovio-a", true, Head::kUp},
                                           LabCase{"rovio-b", false, Head::kUp}, LabCase{"rovio-b", true, Head::kDown}),
                         [](const ::testing::TestParamInfo<LabCase>& info) {
                           std::string name = std::string(info.param.robot) + (info.param.distortion ? "_lens_" : "_pinhole_") +
                                              HeadName(info.param.head);
                           for (char& ch : name) ch = ch == '-' ? '_' : ch;
                           return name;
                         });

// ---------------------------------------------------------------------------
// b. Stereo.

TEST(StereoTest, LevelHeadsArePaperEquationsTwoAndThree) {
  // Equal zero pitch, same forward offset: rho = f (h_up - h_down) / (v_up - v_down)
  // (equation 2) and h_obj = h_up - (v_up - cy) rho / f (equation 3, image y up).
  const RobotParams robot = SimpleRobot(0.0, 0.0);
  const StereoRanging stereo(robot);
  const double fy = robot.camera.fy, cx = robot.camera.cx, cy = robot.camera.cy;
  const double h_down = robot.down.height_m, h_up = robot.up.height_m;
  for (double distance : {0.3, 1.0, 2.5}) {
    for (double z : {0.0, 0.05, 0.3}) {
      const double v_down = cy + fy * (h_down - z) / distance, v_up = cy + fy * (h_up - z) / distance;
      const StereoPoint point = stereo.Triangulate(cx, v_down, cx, v_up);
      const double equation2 = fy * (h_up - h_down) / (v_up - v_down);
      EXPECT_NEAR(point.range_m, equation2, 1e-9);
      EXPECT_NEAR(point.range_m, distance, 1e-9);
      EXPECT_NEAR(point.height_m, h_up - (v_up - cy) * equation2 / fy, 1e-9);
      EXPECT_NEAR(point.height_m, z, 1e-9);
      EXPECT_NEAR(point.bearing_rad, 0.0, 1e-12);
    }
  }
}

TEST(StereoTest, PitchedHeadsWithForwardOffsetsTriangulateByHand) {
  // rovio-a's heights, pitches and forward offsets (no lens, no lateral shift).
  RobotParams robot = RobotWithLens("rovio-a", false);
  robot.up.lateral_m = 0.0;
  const StereoRanging stereo(robot);
  const double fy = robot.camera.fy, cx = robot.camera.cx, cy = robot.camera.cy;
  const HeadPose& down = robot.down;
  const HeadPose& up = robot.up;
  for (double distance : {0.2, 0.6, 1.5}) {
    for (double z : {0.0, 0.04, 0.12, 0.25}) {
      // A point straight ahead, `distance` from the down camera (so distance +
      // forward_down - forward_up from the up one) at height z is depressed by
      // atan((h - z) / d) and so seen at row cy + fy tan(depression - pitch).
      const double d_up = distance + down.forward_m - up.forward_m;
      const double v_down = cy + fy * std::tan(std::atan((down.height_m - z) / distance) - down.pitch_deg * kDegree);
      const double v_up = cy + fy * std::tan(std::atan((up.height_m - z) / d_up) - up.pitch_deg * kDegree);
      const StereoPoint point = stereo.Triangulate(cx, v_down, cx, v_up);
      EXPECT_NEAR(point.range_m, distance, 1e-9 * distance) << distance << " " << z;
      EXPECT_NEAR(point.height_m, z, 1e-9) << distance << " " << z;
    }
  }
  // Rays that do not converge in front of the cameras: no point.
  EXPECT_TRUE(std::isnan(stereo.Triangulate(cx, 300.0, cx, 250.0).range_m));
}

// The face scene in a room kept small (the renderer's set-up grows with the floor area).
Scene SmallFaceScene(double face_x) { return PlainFaceScene(face_x, 1.8, -0.3, face_x + 0.3, 1.2); }

struct FaceCase {
  const char* robot;
  double distance_m;
};

class StereoFaceTest : public ::testing::TestWithParam<FaceCase> {};

TEST_P(StereoFaceTest, BoxFaceBaseFromBothHeadsColumnTruth) {
  const FaceCase c = GetParam();
  const RobotParams robot = RobotWithLens(c.robot, true);
  // The face is `distance_m` ahead of the down camera; its base is on the floor.
  // The column truth traces pixel-centre rays whatever the supersampling, so one
  // sample per pixel (a quarter of the ray-map work) gives the same truth.
  const Renderer renderer(SmallFaceScene(robot.down.forward_m + c.distance_m));
  RenderOptions options = CleanRenderOptions();
  options.supersample = 1;
  const ColumnTruth down = renderer.Render(robot, Head::kDown, Pose2D{}, {}, options, 1).truth;
  const ColumnTruth up = renderer.Render(robot, Head::kUp, Pose2D{}, {}, options, 1).truth;
  const StereoRanging stereo(robot);
  const std::vector<StereoPoint> points = stereo.TriangulateColumns(down.row_px, up.row_px, StereoMatch::kSamePoint);
  int checked = 0;
  for (int u = 0; u < robot.width; ++u) {
    if (!std::isfinite(points[u].range_m)) continue;
    ++checked;
    // Horizontal range to the face plane along the down ray's bearing.
    const double expected = c.distance_m / std::cos(down.bearing_deg[u] * kDegree);
    ASSERT_NEAR(points[u].range_m, expected, 1e-3 * expected) << "column " << u;
    ASSERT_NEAR(points[u].height_m, 0.0, 5e-4) << "column " << u;
  }
  // Only the outermost columns may lack a partner in the up image.
  EXPECT_GT(checked, 600);
  // The paper's same-column pairing is right at the image centre.
  const int cx = static_cast<int>(std::lround(robot.camera.cx));
  const StereoPoint centre = stereo.Triangulate(cx, down.row_px[cx], cx, up.row_px[cx]);
  EXPECT_NEAR(centre.range_m, c.distance_m, 0.01 * c.distance_m);
  EXPECT_NEAR(centre.height_m, 0.0, 0.004);

  // End to end: the three geometric methods, segmented and fused, put the face
  // at distance / cos(bearing) from the down camera in every segment.
  const ColumnRanger ranger(robot, RangingSection{});
  const SegmentLayout layout = SegmentLayoutOf(robot, 24);
  std::vector<SegmentRanges> methods;
  for (RangingMethod method :
       {RangingMethod::kFlatFloorDown, RangingMethod::kFlatFloorUp, RangingMethod::kStereoGeometric}) {
    methods.push_back(SegmentColumns(ranger.Range(method, down.row_px, up.row_px), layout));
  }
  const FusedSegments fused = FuseInverseVariance(methods, RangingSection{});
  for (int s = 0; s < layout.count; ++s) {
    if (methods[0].columns_used[s] < 5) continue;  // a sliver of a segment at the image edge
    const double expected = c.distance_m / std::cos(layout.CentreRad(s));
    EXPECT_NEAR(fused.range_m[s], expected, 0.003 * expected) << "segment " << s;
    EXPECT_EQ(fused.methods_used[s], 3) << "segment " << s;
    for (const SegmentRanges& method : methods) {
      EXPECT_NEAR(method.range_m[s], expected, 0.003 * expected) << RangingMethodName(method.method) << " " << s;
      EXPECT_LT(fused.sigma_m[s], method.sigma_m[s]) << "fusing must reduce the spread";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, StereoFaceTest,
                         ::testing::Values(FaceCase{"rovio-a", 1.0}, FaceCase{"rovio-b", 0.4}),
                         [](const ::testing::TestParamInfo<FaceCase>& info) {
                           return std::string(info.param.robot[6] == 'a' ? "rovio_a" : "rovio_b");
                         });

// ---------------------------------------------------------------------------
// c. Fitted curves and the "ranging" section.

TEST(CurveTest, ModelsEvaluateByHand) {
  RangeCurve curve;
  curve.model = CurveModel::kExp2;
  curve.a = 2.0, curve.b = -0.01, curve.c = 0.5, curve.d = -0.002;
  curve.valid_lo_px = 250.0, curve.valid_hi_px = 479.0;
  // 2 e^-3 + 0.5 e^-0.6 = 2 * 0.0497870684 + 0.5 * 0.5488116361
  EXPECT_NEAR(curve.RangeM(300.0), 0.0995741367 + 0.2744058180, 1e-9);
  // slope: 2 * -0.01 e^-3 + 0.5 * -0.002 e^-0.6
  EXPECT_NEAR(curve.SlopeMPerPx(300.0), -0.000995741367 - 0.000548811636, 1e-12);
  EXPECT_TRUE(std::isnan(curve.RangeM(249.0)));
  EXPECT_TRUE(std::isnan(curve.RangeM(480.0)));
  EXPECT_TRUE(std::isnan(curve.RangeM(kNaN)));
  EXPECT_NEAR(curve.RangeM(250.0), 2.0 * std::exp(-2.5) + 0.5 * std::exp(-0.5), 1e-12);  // ends are valid
  curve.model = CurveModel::kExp2c;
  curve.e = 0.1;
  EXPECT_NEAR(curve.RangeM(300.0), 0.0995741367 + 0.2744058180 + 0.1, 1e-9);
  RangeCurve one;
  one.model = CurveModel::kExp1;
  one.a = 3.0, one.b = 0.02, one.valid_lo_px = 0.0, one.valid_hi_px = 100.0;
  EXPECT_NEAR(one.RangeM(50.0), 3.0 * 2.718281828459045, 1e-9);  // 3 e^1
}

const char* kSectionJson = R"({
  "curves": {
    "ground_down": {"model": "exp2", "params": {"a": 2.0, "b": -0.01, "c": 0.5, "d": -0.002},
                    "valid_px": [250, 479], "fit": {"rms_m": 0.004}},
    "ground_up": {"model": "exp1", "params": {"a": 9.0, "b": -0.008}, "valid_px": [260, 479]}
  },
  "expected_error_m": {"flat_floor_down": [[0.5, 0.01], [1.0, 0.03], [2.0, 0.1]],
                       "ground_up": [[1.0, 0.05]]},
  "covariance_error_m": {"flat_floor_up": [[0.5, 0.002], [1.5, 0.02]]},
  "row_noise_px": 0.7
})";

TEST(CurveTest, SectionParsesAndRoundTrips) {
  const RangingSection section = RangingSectionFromJson(ParseJsonText(kSectionJson, "t"), "params.json");
  ASSERT_TRUE(section.HasCurve(CurveKind::kGroundDown));
  ASSERT_TRUE(section.HasCurve(CurveKind::kGroundUp));
  EXPECT_FALSE(section.HasCurve(CurveKind::kStereo));
  const RangeCurve& down = section.Curve(CurveKind::kGroundDown, "test");
  EXPECT_EQ(down.model, CurveModel::kExp2);
  EXPECT_EQ(down.d, -0.002);
  EXPECT_EQ(down.valid_hi_px, 479.0);
  EXPECT_EQ(down.fit.at("rms_m"), 0.004);
  EXPECT_EQ(section.Curve(CurveKind::kGroundUp, "test").model, CurveModel::kExp1);
  EXPECT_EQ(section.row_noise_px, 0.7);
  ASSERT_NE(section.ExpectedError(RangingMethod::kFlatFloorDown), nullptr);
  EXPECT_EQ(section.ExpectedError(RangingMethod::kStereoGeometric), nullptr);
  ASSERT_NE(section.CovarianceError(RangingMethod::kFlatFloorUp), nullptr);
  EXPECT_NEAR(section.CovarianceError(RangingMethod::kFlatFloorUp)->SigmaM(1.0), 0.011, 1e-12);  // halfway
  EXPECT_EQ(section.CovarianceError(RangingMethod::kFlatFloorDown), nullptr);
  const RangingSection again = RangingSectionFromJson(RangingSectionToJson(section), "again");
  EXPECT_EQ(RangingSectionToJson(again), RangingSectionToJson(section));
  EXPECT_EQ(again.Curve(CurveKind::kGroundDown, "test").RangeM(300.0), down.RangeM(300.0));
}

TEST(CurveTest, ErrorTableInterpolatesInDistance) {
  const RangingSection section = RangingSectionFromJson(ParseJsonText(kSectionJson, "t"), "params.json");
  const ErrorTable& table = *section.ExpectedError(RangingMethod::kFlatFloorDown);
  EXPECT_NEAR(table.SigmaM(0.75), 0.02, 1e-12);   // half way from 0.01 to 0.03
  EXPECT_NEAR(table.SigmaM(1.5), 0.065, 1e-12);   // half way from 0.03 to 0.1
  EXPECT_NEAR(table.SigmaM(0.2), 0.01, 1e-12);    // flat below the first entry
  EXPECT_NEAR(table.SigmaM(3.0), 0.17, 1e-12);    // last segment continued: 0.1 + 0.07
  EXPECT_NEAR(section.ExpectedError(RangingMethod::kGroundUp)->SigmaM(4.0), 0.05, 1e-12);  // one entry
}

TEST(CurveTest, MissingCurveNamesTheField) {
  RobotParams robot = RobotWithLens("rovio-a", false);
  robot.sections["ranging"] = ParseJsonText(kSectionJson, "t");
  const ColumnRanger ranger(robot, LoadRangingSection(robot, "params.json"));
  const std::vector<double> rows(robot.width, 300.0);
  const InputError e = ThrowsInputError([&] { ranger.Range(RangingMethod::kStereoCurve, rows, rows); });
  EXPECT_EQ(e.field(), "ranging.curves.stereo");
  EXPECT_STREQ(e.what(), "params.json: ranging.curves.stereo: missing: method 'stereo' needs it");
  // No section at all: the same.
  const RobotParams bare = RobotWithLens("rovio-a", false);
  const ColumnRanger bare_ranger(bare, LoadRangingSection(bare, "bare.json"));
  EXPECT_EQ(ThrowsInputError([&] { bare_ranger.Range(RangingMethod::kGroundDown, rows, {}); }).field(),
            "ranging.curves.ground_down");
}

TEST(CurveTest, BadSectionsNameTheField) {
  const auto field_of = [](const std::string& text) {
    return ThrowsInputError([&] { RangingSectionFromJson(ParseJsonText(text, "t"), "p.json"); }).field();
  };
  const std::string curve = R"({"curves": {"ground_down": )";
  EXPECT_EQ(field_of(curve + R"({"model": "exp3", "params": {"a": 1, "b": 0}, "valid_px": [0, 1]}}})"),
            "ranging.curves.ground_down.model");
  EXPECT_EQ(field_of(curve + R"({"model": "exp2", "params": {"a": 1, "b": 0, "c": 1}, "valid_px": [0, 1]}}})"),
            "ranging.curves.ground_down.params.d");
  EXPECT_EQ(field_of(curve + R"({"model": "exp1", "params": {"a": 1, "b": 0, "c": 1}, "valid_px": [0, 1]}}})"),
            "ranging.curves.ground_down.params.c");
  EXPECT_EQ(field_of(curve + R"({"model": "exp1", "params": {"a": 1, "b": 0}, "valid_px": [300, 200]}}})"),
            "ranging.curves.ground_down.valid_px");
  EXPECT_EQ(field_of(curve + R"({"model": "exp1", "params": {"a": 1, "b": 9}, "valid_px": [0, 400]}}})"),
            "ranging.curves.ground_down.params");  // e^3600 overflows
  EXPECT_EQ(field_of(R"({"curves": {"sideways": {}}})"), "ranging.curves.sideways");
  EXPECT_EQ(field_of(R"({"expected_error_m": {"flat_floor_down": [[0.5, 0.01], [0.5, 0.02]]}})"),
            "ranging.expected_error_m.flat_floor_down[1]");
  EXPECT_EQ(field_of(R"({"expected_error_m": {"flat_floor_down": [[0.5, -0.01]]}})"),
            "ranging.expected_error_m.flat_floor_down[0]");
  EXPECT_EQ(field_of(R"({"expected_error_m": {"laser": [[0.5, 0.01]]}})"), "ranging.expected_error_m.laser");
  EXPECT_EQ(field_of(R"({"covariance_error_m": {"flat_floor_up": [[0.5, -0.01]]}})"),
            "ranging.covariance_error_m.flat_floor_up[0]");
  EXPECT_EQ(field_of(R"({"row_noise_px": 0})"), "ranging.row_noise_px");
  EXPECT_EQ(field_of(R"({"curve": {}})"), "ranging.curve");
  // NaN cannot be written in a JSON file but can be put in a Json value.
  Json nan_section = ParseJsonText(curve + R"({"model": "exp1", "params": {"a": 1, "b": 0}, "valid_px": [0, 1]}}})", "t");
  nan_section["curves"]["ground_down"]["params"]["a"] = kNaN;
  EXPECT_EQ(ThrowsInputError([&] { RangingSectionFromJson(nan_section, "p.json"); }).field(),
            "ranging.curves.ground_down.params.a");
}

TEST(CurveTest, CurvesGiveForwardDistanceStretchedByBearing) {
  // A constant curve (exp1 with b = 0): forward distance 1.2 m for every row.
  RobotParams robot = RobotWithLens("rovio-a", false);
  robot.sections["ranging"] = {{"curves",
                                {{"ground_down", {{"model", "exp1"}, {"params", {{"a", 1.2}, {"b", 0.0}}}, {"valid_px", {0, 479}}}}}}};
  const RangingSection section = LoadRangingSection(robot, "p.json");
  const std::vector<double> rows(robot.width, 400.0);
  ColumnRangerOptions options;
  options.bearing = BearingMode::kLinear;
  const ColumnRanges stretched = ColumnRanger(robot, section, options).Range(RangingMethod::kGroundDown, rows, {});
  options.curves_give_forward_distance = false;
  const ColumnRanges plain = ColumnRanger(robot, section, options).Range(RangingMethod::kGroundDown, rows, {});
  const double hfov = robot.hfov_deg * kDegree;
  for (int u : {0, 200, 322, 639}) {
    const double bearing = -(u - robot.camera.cx) * hfov / robot.width;  // the linear model by hand
    EXPECT_NEAR(stretched.bearing_rad[u], bearing, 1e-12);
    EXPECT_NEAR(stretched.range_m[u], 1.2 / std::cos(bearing), 1e-12) << u;
    EXPECT_NEAR(plain.range_m[u], 1.2, 1e-12) << u;
  }
}

TEST(ColumnRangerTest, UpHeadRangesAreReferredToTheDownCamera) {
  const RobotParams robot = RobotWithLens("rovio-a", true);
  const ColumnTruth up = PlainLab().Render(robot, Head::kUp, Pose2D{0.0, 0.0, 3.0}, {}, CleanRenderOptions(), 1).truth;
  const ColumnRanges columns = ColumnRanger(robot, RangingSection{}).Range(RangingMethod::kFlatFloorUp, {}, up.row_px);
  EXPECT_EQ(columns.origin_xy_m, Eigen::Vector2d(robot.down.forward_m, robot.down.lateral_m));
  int checked = 0;
  for (int u = 0; u < robot.width; ++u) {
    if (!std::isfinite(up.range_m[u]) || up.range_m[u] > 1.5) continue;
    if (u == 0 || u + 1 == robot.width || std::abs(up.row_px[u - 1] - up.row_px[u]) > 2.0 ||
        std::abs(up.row_px[u + 1] - up.row_px[u]) > 2.0) {
      continue;  // a side silhouette (see LabColumnTruthTest)
    }
    ++checked;
    // The truth is from the up camera centre; move it to the down one by hand.
    const double b = up.bearing_deg[u] * kDegree;
    const double x = robot.up.forward_m + up.range_m[u] * std::cos(b) - robot.down.forward_m;
    const double y = robot.up.lateral_m + up.range_m[u] * std::sin(b) - robot.down.lateral_m;
    ASSERT_NEAR(columns.range_m[u], std::hypot(x, y), 0.005 * std::hypot(x, y)) << u;
    ASSERT_NEAR(columns.bearing_rad[u], std::atan2(y, x), 0.05 * kDegree) << u;
    ASSERT_GT(columns.sigma_m[u], 0.0);
  }
  EXPECT_GT(checked, 500);
}

// ---------------------------------------------------------------------------
// d. Bearing models.

TEST(BearingTest, LinearModelAtCentreAndEdges) {
  const double hfov = 48.5 * kDegree;
  EXPECT_NEAR(LinearBearingRad(319.5, 319.5, 640, hfov), 0.0, 1e-15);
  EXPECT_NEAR(LinearBearingRad(-0.5, 319.5, 640, hfov), 24.25 * kDegree, 1e-12);   // left edge: positive
  EXPECT_NEAR(LinearBearingRad(639.5, 319.5, 640, hfov), -24.25 * kDegree, 1e-12);
  EXPECT_NEAR(LinearBearingRad(479.5, 319.5, 640, hfov), -160.0 * 48.5 / 640.0 * kDegree, 1e-12);
}

TEST(BearingTest, SineModelIsThePapersEquationOne) {
  const double hfov = 48.5 * kDegree;
  // The paper's 632-px image: centre and edges.
  EXPECT_NEAR(SineBearingRad(315.5, 632, hfov), 0.0, 1e-15);
  EXPECT_NEAR(SineBearingRad(-0.5, 632, hfov), 24.25 * kDegree, 1e-12);
  EXPECT_NEAR(SineBearingRad(631.5, 632, hfov), -24.25 * kDegree, 1e-12);
  EXPECT_TRUE(std::isnan(SineBearingRad(640.0, 632, hfov)));
  // pixel = 316 + 316 sin(x / 48.5 * 180 deg) with the paper's x positive to the
  // right and pixel edges at 0 .. 632 (our pixel centres are 0.5 further left):
  // x = 12.125 deg (a bearing of -12.125) gives 316 + 316 sin(45 deg) = 539.446.
  EXPECT_NEAR(SineColumnOfBearing(-12.125 * kDegree, 632, hfov), 316.0 + 316.0 * std::sqrt(0.5) - 0.5, 1e-9);
  EXPECT_NEAR(SineBearingRad(316.0 + 316.0 * std::sqrt(0.5) - 0.5, 632, hfov), -12.125 * kDegree, 1e-12);
  EXPECT_TRUE(std::isnan(SineColumnOfBearing(30.0 * kDegree, 632, hfov)));
  // Through the model: the image width and the file's hfov.
  RobotParams robot = SimpleRobot(0.0, 0.0);
  const BearingModel model(robot, Head::kDown, BearingMode::kSine);
  EXPECT_NEAR(model.BearingRad(-0.5, kNaN), 24.25 * kDegree, 1e-12);
  EXPECT_NEAR(model.BearingRad(319.5, 100.0), 0.0, 1e-15);
}

TEST(BearingTest, ExactModelIsTheRayAzimuth) {
  const RobotParams level = SimpleRobot(0.0, 0.0);
  const BearingModel flat(level, Head::kDown, BearingMode::kExact);
  for (double u : {0.0, 200.0, 639.0}) {
    EXPECT_NEAR(flat.BearingRad(u, 400.0), std::atan(-(u - level.camera.cx) / level.camera.fx), 1e-12) << u;
  }
  const RobotParams pitched = SimpleRobot(20.0, 0.0);
  const BearingModel tilted(pitched, Head::kDown, BearingMode::kExact);
  const double p = 20.0 * kDegree;
  for (double v : {100.0, 400.0}) {
    // Camera ray (x, y, 1) pitched down by p: forward cos p - y sin p, left -x.
    const double x = (600.0 - pitched.camera.cx) / pitched.camera.fx, y = (v - pitched.camera.cy) / pitched.camera.fy;
    EXPECT_NEAR(tilted.BearingRad(600.0, v), std::atan2(-x, std::cos(p) - y * std::sin(p)), 1e-12) << v;
  }
  // NaN row: the principal row.
  EXPECT_NEAR(tilted.BearingRad(600.0, kNaN), tilted.BearingRad(600.0, pitched.camera.cy), 1e-15);
  EXPECT_EQ(ThrowsInputError([] { ParseBearingMode("cosine", "m.json", "bearing"); }).field(), "bearing");
  RobotParams no_fov = level;
  no_fov.hfov_deg = 0.0;
  EXPECT_EQ(ThrowsInputError([&] { BearingModel(no_fov, Head::kDown, BearingMode::kLinear); }).field(), "hfov_deg");
  EXPECT_EQ(ThrowsInputError([&] { SegmentLayoutOf(no_fov, 24); }).field(), "hfov_deg");
  EXPECT_EQ(ParseBearingMode("sine", "", ""), BearingMode::kSine);
}

// ---------------------------------------------------------------------------
// e. Segments and fusion.

SegmentLayout PaperLayout() { return SegmentLayout{24, 48.5 * kDegree}; }

TEST(SegmentTest, TwentyFourSegmentsOverTheFieldOfView) {
  const SegmentLayout layout = PaperLayout();
  const double w = 48.5 / 24.0;  // deg
  EXPECT_NEAR(layout.CentreRad(0), (-24.25 + w / 2) * kDegree, 1e-12);
  EXPECT_NEAR(layout.CentreRad(23), (24.25 - w / 2) * kDegree, 1e-12);
  EXPECT_EQ(layout.SegmentOf(0.01 * kDegree), 12);
  EXPECT_EQ(layout.SegmentOf(-0.01 * kDegree), 11);
  EXPECT_EQ(layout.SegmentOf(-24.25 * kDegree), 0);
  EXPECT_EQ(layout.SegmentOf(24.25 * kDegree), 23);
  EXPECT_EQ(layout.SegmentOf((-24.25 + 5.5 * w) * kDegree), 5);
  EXPECT_EQ(layout.SegmentOf(24.3 * kDegree), -1);
  EXPECT_EQ(layout.SegmentOf(kNaN), -1);
}

// Columns at given bearings (deg) with given ranges.
ColumnRanges HandColumns(const std::vector<double>& bearings_deg, const std::vector<double>& ranges,
                         const std::vector<double>& sigmas = {}) {
  ColumnRanges columns;
  for (double b : bearings_deg) columns.bearing_rad.push_back(b * kDegree);
  columns.range_m = ranges;
  columns.sigma_m = sigmas.empty() ? std::vector<double>(ranges.size(), kNaN) : sigmas;
  return columns;
}

TEST(SegmentTest, SegmentRangeIsTheMedianOfItsColumns) {
  const double w = 48.5 / 24.0;
  const double s5 = -24.25 + 5.5 * w, s7 = -24.25 + 7.5 * w, s10 = -24.25 + 10.5 * w;
  const ColumnRanges columns = HandColumns(
      {s5, s5 + 0.3, s5 - 0.3, s5 + 0.1, s7, s7, s7, s7, s10, 40.0},
      {1.0, 3.0, 2.0, kNaN, 1.0, 10.0, 2.0, 4.0, kNaN, 0.5}, {0.1, 0.3, 0.2, 0.9, 0.01, 0.01, 0.02, 0.04, 0.5, 0.5});
  const SegmentRanges segments = SegmentColumns(columns, PaperLayout());
  ASSERT_EQ(segments.range_m.size(), 24u);
  EXPECT_EQ(segments.range_m[5], 2.0);  // median of 1, 3, 2 (NaN ignored)
  EXPECT_EQ(segments.columns_used[5], 3);
  EXPECT_NEAR(segments.sigma_m[5], 0.2, 1e-15);
  EXPECT_EQ(segments.range_m[7], 3.0);  // median of 1, 10, 2, 4 = (2 + 4) / 2
  EXPECT_NEAR(segments.sigma_m[7], 0.015, 1e-15);
  EXPECT_TRUE(std::isnan(segments.range_m[10]));  // only a NaN
  EXPECT_EQ(segments.columns_used[10], 0);
  EXPECT_TRUE(std::isnan(segments.range_m[0]));
  EXPECT_EQ(segments.column_segment[0], 5);
  EXPECT_EQ(segments.column_segment[8], 10);
  EXPECT_EQ(segments.column_segment[9], -1);  // 40 deg: outside the field of view
  EXPECT_NEAR(segments.bearing_rad[7], s7 * kDegree, 1e-12);
  EXPECT_TRUE(std::isnan(MedianOfFinite({kNaN})));
}

// One method's segments with given per-segment ranges and pixel-noise sigmas.
SegmentRanges HandSegments(RangingMethod method, const std::vector<double>& ranges, const std::vector<double>& sigmas) {
  SegmentRanges segments;
  segments.method = method;
  segments.layout = SegmentLayout{static_cast<int>(ranges.size()), 48.5 * kDegree};
  for (int s = 0; s < segments.layout.count; ++s) segments.bearing_rad.push_back(segments.layout.CentreRad(s));
  segments.range_m = ranges;
  segments.sigma_m = sigmas;
  segments.columns_used.assign(ranges.size(), 1);
  return segments;
}

TEST(FusionTest, PaperRuleAveragesExceptVeryNear) {
  const SegmentRanges down = HandSegments(RangingMethod::kGroundDown, {0.05, 0.30, kNaN, kNaN, 0.079}, {0.001, 0.01, 0.01, 0.01, 0.002});
  const SegmentRanges up = HandSegments(RangingMethod::kGroundUp, {0.50, 0.33, 0.40, kNaN, 0.2}, {0.02, 0.02, 0.02, 0.02, 0.02});
  const SegmentRanges stereo = HandSegments(RangingMethod::kStereoCurve, {0.60, 0.36, 0.50, kNaN, 0.3}, {0.02, 0.02, 0.04, 0.02, 0.02});
  const FusedSegments fused = FusePaperRule(down, up, stereo, RangingSection{});
  EXPECT_EQ(fused.range_m[0], 0.05);  // under 80 mm: the low head alone
  EXPECT_EQ(fused.sigma_m[0], 0.001);
  EXPECT_EQ(fused.methods_used[0], 1);
  EXPECT_NEAR(fused.range_m[1], 0.33, 1e-15);                     // (0.30 + 0.33 + 0.36) / 3
  EXPECT_NEAR(fused.sigma_m[1], 0.03 / 3.0, 1e-15);               // sqrt(0.01^2 + 2 * 0.02^2) / 3
  EXPECT_NEAR(fused.range_m[2], 0.45, 1e-15);                     // the two that have one
  EXPECT_NEAR(fused.sigma_m[2], std::sqrt(0.0004 + 0.0016) / 2, 1e-15);
  EXPECT_TRUE(std::isnan(fused.range_m[3]));
  EXPECT_EQ(fused.methods_used[3], 0);
  EXPECT_EQ(fused.range_m[4], 0.079);  // 79 mm is under 80 mm
}

TEST(FusionTest, InverseVarianceIsTheWeightedMean) {
  // Pixel-noise sigmas only (no tables): weights 1/0.01^2, 1/0.02^2, 1/0.04^2 = 10000, 2500, 625.
  const std::vector<SegmentRanges> methods = {
      HandSegments(RangingMethod::kFlatFloorDown, {1.00, kNaN}, {0.01, 0.01}),
      HandSegments(RangingMethod::kFlatFloorUp, {1.06, 2.0}, {0.02, 0.05}),
      HandSegments(RangingMethod::kStereoGeometric, {0.90, kNaN}, {0.04, 0.01})};
  const FusedSegments fused = FuseInverseVariance(methods, RangingSection{});
  EXPECT_NEAR(fused.range_m[0], (10000 * 1.00 + 2500 * 1.06 + 625 * 0.90) / 13125.0, 1e-12);
  EXPECT_NEAR(fused.sigma_m[0], 1.0 / std::sqrt(13125.0), 1e-12);
  EXPECT_EQ(fused.methods_used[0], 3);
  EXPECT_EQ(fused.range_m[1], 2.0);  // one method: itself
  EXPECT_NEAR(fused.sigma_m[1], 0.05, 1e-15);

  // With tables, evaluated at the median of the candidates (1.00 here): the
  // flat_floor_down table gives 0.03 at 1.0 m, overriding its pixel sigma;
  // the others keep theirs.
  const RangingSection section = RangingSectionFromJson(ParseJsonText(kSectionJson, "t"), "params.json");
  const FusedSegments tabled = FuseInverseVariance(methods, section);
  const double w0 = 1 / (0.03 * 0.03), w1 = 2500, w2 = 625;
  EXPECT_NEAR(tabled.range_m[0], (w0 * 1.00 + w1 * 1.06 + w2 * 0.90) / (w0 + w1 + w2), 1e-12);
  EXPECT_NEAR(tabled.sigma_m[0], 1.0 / std::sqrt(w0 + w1 + w2), 1e-12);

  // No usable sigma anywhere: the plain mean, sigma unknown.
  const FusedSegments blind = FuseInverseVariance(
      {HandSegments(RangingMethod::kGroundDown, {1.0}, {kNaN}), HandSegments(RangingMethod::kStereoCurve, {2.0}, {kNaN})},
      RangingSection{});
  EXPECT_EQ(blind.range_m[0], 1.5);
  EXPECT_TRUE(std::isnan(blind.sigma_m[0]));
  // Different layouts cannot be fused.
  EXPECT_EQ(ThrowsInputError([&] {
              FuseInverseVariance({methods[0], HandSegments(RangingMethod::kGroundUp, {1.0}, {0.1})}, RangingSection{});
            }).field(),
            "segments.ground_up");
}

// The "bands" list (written by `rovio calibrate`): which method to use where.
const char* kBandsJson = R"({
  "curves": {"ground_down": {"model": "exp1", "params": {"a": 9.0, "b": -0.008}, "valid_px": [100, 479]}},
  "expected_error_m": {"flat_floor_down": [[0.5, 0.002], [2.0, 0.05]], "stereo_geometric": [[0.5, 0.004], [2.0, 0.03]]},
  "bands": [{"from_m": 0.0, "to_m": 0.6, "method": "flat_floor_down", "expected_error_m": 0.002},
            {"from_m": 0.6, "to_m": 1.2, "method": "ground_down"},
            {"from_m": 1.5, "to_m": 3.0, "method": "stereo_geometric", "expected_error_m": 0.03}]
})";

TEST(BandsTest, SectionParsesAndRoundTrips) {
  const RangingSection section = RangingSectionFromJson(ParseJsonText(kBandsJson, "t"), "params.json");
  ASSERT_EQ(section.bands.size(), 3u);
  EXPECT_EQ(section.bands[0].method, RangingMethod::kFlatFloorDown);
  EXPECT_EQ(section.bands[0].expected_error_m, 0.002);
  EXPECT_EQ(section.bands[1].method, RangingMethod::kGroundDown);
  EXPECT_TRUE(std::isnan(section.bands[1].expected_error_m));  // optional
  EXPECT_EQ(section.bands[2].from_m, 1.5);
  const RangingSection again = RangingSectionFromJson(RangingSectionToJson(section), "again");
  EXPECT_EQ(RangingSectionToJson(again), RangingSectionToJson(section));
  // A file without bands keeps working, and writes none.
  const RangingSection old = RangingSectionFromJson(ParseJsonText(kSectionJson, "t"), "params.json");
  EXPECT_TRUE(old.bands.empty());
  EXPECT_FALSE(RangingSectionToJson(old).contains("bands"));
  EXPECT_EQ(old.BandAt(1.0), nullptr);
}

TEST(BandsTest, BandAtClampsAndTakesTheNearerAcrossAGap) {
  const RangingSection section = RangingSectionFromJson(ParseJsonText(kBandsJson, "t"), "params.json");
  EXPECT_EQ(section.BandAt(0.3), &section.bands[0]);
  EXPECT_EQ(section.BandAt(0.6), &section.bands[1]);  // [from, to)
  EXPECT_EQ(section.BandAt(1.19), &section.bands[1]);
  EXPECT_EQ(section.BandAt(1.3), &section.bands[1]);  // gap 1.2-1.5: 0.1 from the first, 0.2 from the second
  EXPECT_EQ(section.BandAt(1.4), &section.bands[2]);
  EXPECT_EQ(section.BandAt(9.0), &section.bands[2]);  // beyond the last: the last
  EXPECT_EQ(section.BandAt(kNaN), nullptr);
}

TEST(BandsTest, ChooseByBandTakesTheBandsMethodAtTheMedianCandidate) {
  const RangingSection section = RangingSectionFromJson(ParseJsonText(kBandsJson, "t"), "params.json");
  // Median of 0.50, 0.52, 0.70 is 0.52: band 0, flat_floor_down.
  BandChoice c = ChooseByBand(section, {{RangingMethod::kFlatFloorDown, 0.50},
                                        {RangingMethod::kGroundDown, 0.52},
                                        {RangingMethod::kStereoGeometric, 0.70}});
  EXPECT_EQ(c.method, RangingMethod::kFlatFloorDown);
  EXPECT_EQ(c.range_m, 0.50);
  EXPECT_EQ(c.reference_m, 0.52);
  EXPECT_TRUE(c.band_method);
  // Median 0.9 (mean of the middle two of 0.8, 0.9 -> even count: 0.85, 0.95): band 1, ground_down.
  c = ChooseByBand(section, {{RangingMethod::kFlatFloorDown, 0.85}, {RangingMethod::kGroundDown, 0.95}});
  EXPECT_EQ(c.method, RangingMethod::kGroundDown);
  EXPECT_NEAR(c.reference_m, 0.9, 1e-15);
  // The band's method has no range here: the candidate with the smaller
  // expected error at the reference (2.0 m: flat floor 0.05, stereo 0.03).
  c = ChooseByBand(section, {{RangingMethod::kFlatFloorDown, 2.0}, {RangingMethod::kStereoGeometric, kNaN},
                             {RangingMethod::kGroundUp, 2.0}});
  EXPECT_EQ(c.method, RangingMethod::kFlatFloorDown);  // ground_up has no table: last
  EXPECT_FALSE(c.band_method);
  c = ChooseByBand(section, {{RangingMethod::kFlatFloorDown, 2.0}, {RangingMethod::kStereoGeometric, 2.1}});
  EXPECT_EQ(c.method, RangingMethod::kStereoGeometric);  // the band's (1.5-3.0)
  EXPECT_TRUE(std::isnan(ChooseByBand(section, {{RangingMethod::kFlatFloorDown, kNaN}}).range_m));
}

TEST(BandsTest, FuseByBandsTakesEachSegmentsBandMethod) {
  const RangingSection section = RangingSectionFromJson(ParseJsonText(kBandsJson, "t"), "params.json");
  const std::vector<SegmentRanges> methods = {
      HandSegments(RangingMethod::kFlatFloorDown, {0.50, 2.00, kNaN}, {0.01, 0.01, 0.01}),
      HandSegments(RangingMethod::kStereoGeometric, {0.70, 2.10, kNaN}, {0.02, 0.02, 0.02})};
  const FusedSegments fused = FuseByBands(methods, section);
  // Segment 0: median 0.60 -> band 1 (ground_down, absent) -> smaller table error
  // at 0.60 (flat floor 0.002 + (0.05 - 0.002) * 0.1 / 1.5 = 0.0052 vs stereo
  // 0.004 + 0.026 * 0.1 / 1.5 = 0.0057): flat floor.
  EXPECT_EQ(fused.range_m[0], 0.50);
  EXPECT_NEAR(fused.sigma_m[0], 0.002 + 0.048 * (0.50 - 0.5) / 1.5, 1e-12);  // its table at the chosen range
  // Segment 1: median 2.05 -> band 2, stereo_geometric.
  EXPECT_EQ(fused.range_m[1], 2.10);
  EXPECT_EQ(fused.methods_used[1], 1);
  EXPECT_TRUE(std::isnan(fused.range_m[2]));  // no candidate
}

TEST(BandsTest, BadBandsNameTheField) {
  const auto field_of = [](const std::string& bands) {
    const std::string text = R"({"bands": )" + bands + "}";
    return ThrowsInputError([&] { RangingSectionFromJson(ParseJsonText(text, "t"), "p.json"); }).field();
  };
  EXPECT_EQ(field_of(R"([])"), "ranging.bands");
  EXPECT_EQ(field_of(R"([{"from_m": 0.5, "to_m": 0.5, "method": "flat_floor_down"}])"), "ranging.bands[0].to_m");
  EXPECT_EQ(field_of(R"([{"from_m": 0, "to_m": 1, "method": "flat_floor_down"},
                         {"from_m": 0.9, "to_m": 2, "method": "flat_floor_up"}])"),
            "ranging.bands[1].from_m");
  EXPECT_EQ(field_of(R"([{"from_m": 0, "to_m": 1, "method": "laser"}])"), "ranging.bands[0].method");
  EXPECT_EQ(field_of(R"([{"from_m": 0, "to_m": 1, "method": "stereo"}])"), "ranging.bands[0].method");  // no curve
  EXPECT_EQ(field_of(R"([{"from_m": -1, "to_m": 1, "method": "flat_floor_down"}])"), "ranging.bands[0].from_m");
  EXPECT_EQ(field_of(R"([{"from_m": 0, "to_m": 1, "method": "flat_floor_down", "expected_error_m": 0}])"),
            "ranging.bands[0].expected_error_m");
  EXPECT_EQ(field_of(R"([{"from_m": 0, "to_m": 1, "method": "flat_floor_down", "why": 1}])"), "ranging.bands[0].why");
}

}  // namespace
}  // namespace rovio
