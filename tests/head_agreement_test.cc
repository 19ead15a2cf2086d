// Head agreement (core/head_agreement.h) on boundaries worked out by hand
// (tests/two_heads_util.h: the row of a point on a wall square ahead).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/head_agreement.h"
#include "tests/two_heads_util.h"

namespace rovio {
namespace {

constexpr double kDegree = kTwoHeadsDegree;

// An edge map with no gradient except |d/dv| = `magnitude` (Sobel units) on
// the rows nearest `rows` (all columns), and a faint floor texture below.
EdgeMap MapWithGradientAt(const RobotParams& p, const std::vector<double>& rows, double magnitude) {
  EdgeMap map;
  map.dy = cv::Mat(p.height, p.width, CV_16SC1, cv::Scalar(0));
  map.dx = cv::Mat(p.height, p.width, CV_16SC1, cv::Scalar(0));
  map.edges = cv::Mat(p.height, p.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < p.height; ++v) {
    for (int u = 0; u < p.width; ++u) map.dy.at<int16_t>(v, u) = static_cast<int16_t>(((u + v) % 7) * kEdgeGreyScale);
  }
  for (double row : rows) {
    const int v = static_cast<int>(std::lround(row));
    for (int u = 0; u < p.width; ++u) map.dy.at<int16_t>(v, u) = static_cast<int16_t>(magnitude * kEdgeGreyScale);
  }
  return map;
}

std::vector<double> Constant(const RobotParams& p, double row) { return std::vector<double>(p.width, row); }

TEST(HeadAgreementTest, BothHeadsOnOneWallBaseAgree) {
  const RobotParams p = TwoHeads();
  const double down_row = RowOf(p, p.down, 1.5, 0.0), up_row = RowOf(p, p.up, 1.5, 0.0);
  const HeadAgreementChecker checker(p);
  const HeadAgreement a = checker.Check(Constant(p, down_row), MapWithGradientAt(p, {down_row}, 80),
                                        Constant(p, up_row), MapWithGradientAt(p, {up_row}, 80));
  // The up camera sits 1.5 cm further ahead, so it sees the wall's base a
  // little wider: the down head's outermost columns fall outside its image.
  EXPECT_GE(a.down.Count(HeadVerdict::kAgreed), p.width - 4);
  EXPECT_EQ(a.down.Count(HeadVerdict::kAgreed) + a.down.Count(HeadVerdict::kUnseen), p.width);
  EXPECT_EQ(a.up.Count(HeadVerdict::kAgreed), p.width);
  EXPECT_DOUBLE_EQ(a.down.rows_px[320], down_row);
}

TEST(HeadAgreementTest, BaseboardTopSeenByOneHeadIsRejectedAndTheOthersBaseKept) {
  const RobotParams p = TwoHeads();
  // The down head's lowest edge is an 8 cm baseboard's top (its base is too
  // faint for it), the up head finds the base: the down row ranges to 1.5 *
  // 0.09 / 0.01 = 13.5 m, the up row to 1.5 m.
  const double down_top = RowOf(p, p.down, 1.5, 0.08), down_base = RowOf(p, p.down, 1.5, 0.0);
  const double up_base = RowOf(p, p.up, 1.5, 0.0);
  ASSERT_LT(down_top, down_base - 10.0);
  const HeadAgreementChecker checker(p);
  // The down image has a weak gradient at the base (30 against a floor texture of at most 6).
  const HeadAgreement a = checker.Check(Constant(p, down_top), MapWithGradientAt(p, {down_top, down_base}, 30),
                                        Constant(p, up_base), MapWithGradientAt(p, {up_base}, 80));
  EXPECT_EQ(a.down.Count(HeadVerdict::kRejected), p.width);
  EXPECT_TRUE(std::isnan(a.down.rows_px[100]));
  EXPECT_EQ(a.up.Count(HeadVerdict::kSupported), p.width);
  EXPECT_DOUBLE_EQ(a.up.rows_px[100], up_base);
}

TEST(HeadAgreementTest, ContradictedBoundaryWithoutSupportIsRejected) {
  const RobotParams p = TwoHeads();
  // Same, but the down image shows nothing at the base: neither head's row can
  // be confirmed, so both are dropped (a doubtful boundary clears nothing).
  const double down_top = RowOf(p, p.down, 1.5, 0.08), up_base = RowOf(p, p.up, 1.5, 0.0);
  const HeadAgreementChecker checker(p);
  const HeadAgreement a = checker.Check(Constant(p, down_top), MapWithGradientAt(p, {down_top}, 30),
                                        Constant(p, up_base), MapWithGradientAt(p, {up_base}, 80));
  EXPECT_EQ(a.down.Count(HeadVerdict::kRejected), p.width);
  EXPECT_EQ(a.up.Count(HeadVerdict::kRejected), p.width);
}

TEST(HeadAgreementTest, FloorNearerThanTheUpHeadSeesIsUnseenAndKept) {
  const RobotParams p = TwoHeads();
  // The up head's lowest row sees the floor at forward distance
  // h / tan(pitch + atan((479.5 - cy) / fy)) = 0.15 / tan(5.5 deg + 18.9 deg) = 0.33 m
  // from its camera: a box base 0.25 m ahead of the robot is below its image.
  const double down_row = RowOf(p, p.down, 0.25, 0.0);
  ASSERT_GT(RowOf(p, p.up, 0.25, 0.0), 479.5);
  const double up_far = RowOf(p, p.up, 2.0, 0.0);  // the up head sees something further away
  const HeadAgreementChecker checker(p);
  const HeadAgreement a = checker.Check(Constant(p, down_row), MapWithGradientAt(p, {down_row}, 80),
                                        Constant(p, up_far), MapWithGradientAt(p, {up_far}, 80));
  EXPECT_EQ(a.down.Count(HeadVerdict::kUnseen), p.width);
  EXPECT_DOUBLE_EQ(a.down.rows_px[320], down_row);
}

TEST(HeadAgreementTest, RowsAboveTheHorizonGiveNoVerdict) {
  const RobotParams p = TwoHeads();
  const double horizon_down = p.camera.cy - p.camera.fy * std::tan(p.down.pitch_deg * kDegree);
  const HeadAgreementChecker checker(p);
  const HeadAgreement a = checker.Check(Constant(p, horizon_down - 5.0), MapWithGradientAt(p, {}, 0),
                                        std::vector<double>(p.width, std::nan("")), MapWithGradientAt(p, {}, 0));
  EXPECT_EQ(a.down.Count(HeadVerdict::kNone), p.width);
  EXPECT_EQ(a.up.Count(HeadVerdict::kNone), p.width);
}

TEST(HeadAgreementTest, FloorGradientLevelIsTheQuantileBelowTheBoundary) {
  const RobotParams p = TwoHeads();
  // Below row 200 the texture takes the values 0..6 equally often: its 0.5
  // quantile is 3 (rank floor(0.5 (n - 1)) of the sorted sample).
  const EdgeMap map = MapWithGradientAt(p, {}, 0);
  EXPECT_NEAR(FloorGradientLevel(map, Constant(p, 200.0), 0.5), 3.0, 1.0);
  EXPECT_DOUBLE_EQ(FloorGradientLevel(map, std::vector<double>(p.width, std::nan("")), 0.5), 0.0);
}

TEST(HeadAgreementTest, BadOptionsNameTheOption) {
  HeadAgreementOptions options;
  options.support_quantile = 1.0;
  try {
    HeadAgreementChecker checker(TwoHeads(), options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "head_agreement.support_quantile");
  }
}

}  // namespace
}  // namespace rovio
