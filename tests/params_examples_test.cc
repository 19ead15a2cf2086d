// The parameter file's encoded sections against a fixed, committed example
// (tests/data/params-example/example.params.json, written once by the
// make_example.py beside it from docs/colors.md's and docs/calibration.md's
// descriptions, not by this code): today's reader must still load it and
// decode the values worked out by hand below, and today's writer must write it
// back unchanged. A format change that breaks existing parameter files fails
// here, and so does a writer that drops a field (row_noise_px, a band's
// expected_error_m), which a round trip of the writer with itself cannot see.
//
// Also calib's curve evaluation against the formula evaluated by hand and
// against core's RangeCurve, which reads the curves calib exports.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "calib/curve_fit.h"
#include "core/color_table.h"
#include "core/json_fields.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

std::string ExamplePath() {
  return (SourceDir() / "tests" / "data" / "params-example" / "example.params.json").string();
}

class ParamsExample : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ExamplePath();
    ASSERT_TRUE(fs::exists(path_)) << path_;
    params_ = LoadRobotParams(path_);
  }
  std::string path_;
  RobotParams params_;
};

TEST_F(ParamsExample, RangingSectionDecodesToTheHandValues) {
  const RangingSection s = LoadRangingSection(params_, path_);
  EXPECT_DOUBLE_EQ(s.row_noise_px, 0.7);  // not the default 1.0
  ASSERT_EQ(s.bands.size(), 3u);
  EXPECT_EQ(s.bands[0].method, RangingMethod::kGroundDown);
  EXPECT_EQ(s.bands[1].method, RangingMethod::kStereoGeometric);
  EXPECT_EQ(s.bands[2].method, RangingMethod::kFlatFloorDown);
  EXPECT_DOUBLE_EQ(s.bands[0].expected_error_m, 0.012);
  EXPECT_DOUBLE_EQ(s.bands[1].expected_error_m, 0.04);
  EXPECT_DOUBLE_EQ(s.bands[2].expected_error_m, 0.15);
  EXPECT_DOUBLE_EQ(s.bands[1].from_m, 0.8);
  EXPECT_DOUBLE_EQ(s.bands[2].to_m, 6.0);
  // Bands by distance: 0.5 m in the first, 1.0 m in the second, 7 m past the last.
  EXPECT_EQ(s.BandAt(0.5), &s.bands[0]);
  EXPECT_EQ(s.BandAt(1.0), &s.bands[1]);
  EXPECT_EQ(s.BandAt(7.0), &s.bands[2]);

  // ground_down, exp2c: 5 e^(-0.01 x) + 0.5 e^(-0.002 x) + 0.1; at x = 300:
  // 5 e^-3 + 0.5 e^-0.6 + 0.1 = 0.248935 + 0.274406 + 0.1 = 0.623341 m.
  ASSERT_TRUE(s.HasCurve(CurveKind::kGroundDown));
  const RangeCurve& down = s.curves.at(CurveKind::kGroundDown);
  EXPECT_EQ(down.model, CurveModel::kExp2c);
  EXPECT_NEAR(down.RangeM(300.0), 0.6233412, 1e-7);
  EXPECT_DOUBLE_EQ(down.valid_lo_px, 250.0);
  EXPECT_DOUBLE_EQ(down.valid_hi_px, 479.0);
  EXPECT_TRUE(std::isnan(down.RangeM(249.0)));  // below valid_px
  // Its slope: -0.05 e^-3 - 0.001 e^-0.6 = -0.00248935 - 0.00054881 = -0.00303817 m/px.
  EXPECT_NEAR(down.SlopeMPerPx(300.0), -0.00303817, 1e-8);
  // stereo, exp1: 2 e^(-0.05 x); at x = 20: 2 / e = 0.735759 m.
  ASSERT_TRUE(s.HasCurve(CurveKind::kStereo));
  EXPECT_NEAR(s.curves.at(CurveKind::kStereo).RangeM(20.0), 0.7357589, 1e-7);
  EXPECT_FALSE(s.HasCurve(CurveKind::kGroundUp));

  // flat_floor_down's expected error: [[0.5, 0.01], [1.0, 0.03], [2.0, 0.10]]:
  // 0.01 below 0.5 m, halfway from 1 to 2 m 0.065, and beyond 2 m the last
  // segment's slope 0.07 per metre: 0.17 at 3 m.
  const ErrorTable* table = s.ExpectedError(RangingMethod::kFlatFloorDown);
  ASSERT_NE(table, nullptr);
  EXPECT_NEAR(table->SigmaM(0.2), 0.01, 1e-12);
  EXPECT_NEAR(table->SigmaM(1.5), 0.065, 1e-12);
  EXPECT_NEAR(table->SigmaM(3.0), 0.17, 1e-12);
  EXPECT_EQ(s.ExpectedError(RangingMethod::kStereoGeometric), nullptr);
}

TEST_F(ParamsExample, RangingSectionIsWrittenBackAsTheFileHasIt) {
  const Json written = RangingSectionToJson(LoadRangingSection(params_, path_));
  const Json file = ReadJsonFile(path_).at("ranging");
  EXPECT_EQ(written, file) << "written:\n" << written.dump(1) << "\nfile:\n" << file.dump(1);
}

TEST_F(ParamsExample, ColourTableDecodesToTheHandTable) {
  const ColorsSection colors = LoadColorsSection(params_, path_);
  const ColorTable& t = colors.table;
  EXPECT_EQ(t.bits(), 3);
  EXPECT_EQ(t.classes(), (std::vector<std::string>{"cone", "tag"}));
  // Cone: channels quantised to 3 bits (value >> 5) r >= 6, 2 <= g <= 4, b <= 2;
  // tag: g >= 5, r <= 3, b <= 3 (make_example.py).
  EXPECT_EQ(t.Lookup(255, 128, 0), 1);   // 7, 4, 0: cone
  EXPECT_EQ(t.Lookup(200, 64, 64), 1);   // 6, 2, 2: cone
  EXPECT_EQ(t.Lookup(200, 63, 64), 0);   // 6, 1, 2: too little green
  EXPECT_EQ(t.Lookup(200, 64, 96), 0);   // 6, 2, 3: too much blue
  EXPECT_EQ(t.Lookup(40, 200, 60), 2);   // 1, 6, 1: tag
  EXPECT_EQ(t.Lookup(127, 160, 127), 2); // 3, 5, 3: tag
  EXPECT_EQ(t.Lookup(128, 160, 127), 0); // 4, 5, 3: too much red
  EXPECT_EQ(t.Lookup(128, 128, 128), 0); // grey
  EXPECT_EQ(t.Lookup(0, 0, 0), 0);
  // 2 x 3 x 3 = 18 cone cells, 4 x 3 x 4 = 48 tag cells of 512.
  ASSERT_EQ(t.labels().size(), 512u);
  EXPECT_EQ(std::count(t.labels().begin(), t.labels().end(), 1), 18);
  EXPECT_EQ(std::count(t.labels().begin(), t.labels().end(), 2), 48);
  // A pixel through the image path as through Lookup: BGR order.
  cv::Mat image(1, 2, CV_8UC3);
  image.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 128, 255);  // B, G, R of the cone colour
  image.at<cv::Vec3b>(0, 1) = cv::Vec3b(60, 200, 40);  // the tag colour
  const cv::Mat labels = t.Classify(image);
  EXPECT_EQ(labels.at<uint8_t>(0, 0), 1);
  EXPECT_EQ(labels.at<uint8_t>(0, 1), 2);
}

TEST_F(ParamsExample, ColourTableIsWrittenBackAsTheFileHasIt) {
  const Json written = ColorsSectionToJson(LoadColorsSection(params_, path_));
  const Json file = ReadJsonFile(path_).at("colors");
  EXPECT_EQ(written.at("table"), file.at("table"));
  EXPECT_EQ(written.at("bits_per_channel"), 3);
  EXPECT_EQ(written.at("classes"), file.at("classes"));
}

// calib evaluates exactly the formula, by hand: exp2c a e^(b x) + c e^(d x) + e.
TEST(CurveEvaluation, CalibMatchesTheFormulaByHandAndCoresRangeCurve) {
  const std::vector<double> p = {5.0, -0.01, 0.5, -0.002, 0.1};
  EXPECT_NEAR(EvaluateFit(FitModel::kExp2c, p, 300.0), 0.6233412, 1e-7);
  EXPECT_NEAR(EvaluateFit(FitModel::kExp2, {5.0, -0.01, 0.5, -0.002}, 300.0), 0.5233412, 1e-7);
  EXPECT_NEAR(EvaluateFit(FitModel::kExp1, {2.0, -0.05}, 20.0), 0.7357589, 1e-7);
  // pinhole a / (x - b) + c: 30 / (20 - 5) + 0.25 = 2.25.
  EXPECT_NEAR(EvaluateFit(FitModel::kPinhole, {30.0, 5.0, 0.25}, 20.0), 2.25, 1e-12);
  RangeCurve curve;
  curve.model = CurveModel::kExp2c;
  curve.a = p[0], curve.b = p[1], curve.c = p[2], curve.d = p[3], curve.e = p[4];
  curve.valid_lo_px = 0.0;
  curve.valid_hi_px = 480.0;
  for (double x : {0.0, 100.0, 250.0, 479.0}) EXPECT_NEAR(EvaluateFit(FitModel::kExp2c, p, x), curve.RangeM(x), 1e-12) << x;
}

// A fit to points made with std::exp here (not with the code under test) comes
// back as those coefficients, and core's RangeCurve built from them in calib's
// export order (a, b, c, d, e: calib/calibration.cc) ranges as the points do.
TEST(CurveEvaluation, Exp2cFitOfHandMadePointsRangesInCore) {
  std::vector<double> x, y;
  for (int i = 0; i <= 46; ++i) {
    const double row = 250.0 + 5.0 * i;
    x.push_back(row);
    y.push_back(5.0 * std::exp(-0.01 * row) + 0.5 * std::exp(-0.002 * row) + 0.1);
  }
  const CurveFit fit = FitCurve(FitModel::kExp2c, x, y);
  ASSERT_EQ(fit.params.size(), 5u);
  RangeCurve curve;
  curve.model = CurveModel::kExp2c;
  double* coefficients[] = {&curve.a, &curve.b, &curve.c, &curve.d, &curve.e};
  for (size_t i = 0; i < 5; ++i) *coefficients[i] = fit.params[i];
  curve.valid_lo_px = 250.0;
  curve.valid_hi_px = 480.0;
  // Exact points: the fit is exact to well under a millimetre everywhere in range.
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(curve.RangeM(x[i]), y[i], 1e-4) << x[i];
  EXPECT_LT(fit.rmse, 1e-4);
}

}  // namespace
}  // namespace rovio
