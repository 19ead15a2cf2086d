// Free space only where it was seen (core/free_space.h): floor ends read off a
// mask by hand, and both heads' floor ends on a wall square ahead
// (tests/two_heads_util.h): at its base they are one floor point and agree; an
// end above the floor (a baseboard the floor model took for carpet) is a
// different floor point for each head and clears nothing.

#include "core/free_space.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "tests/two_heads_util.h"

namespace rovio {
namespace {

constexpr int kScale = 4;

// A mask at 1 / kScale that is floor below full-image row `row` in every
// column: mask row m covers image rows m kScale ... m kScale + 3 and is floor
// when all of them are below `row`.
cv::Mat MaskFloorBelow(const RobotParams& p, double row) {
  cv::Mat mask(p.height / kScale, p.width / kScale, CV_8UC1, cv::Scalar(0));
  for (int m = 0; m < mask.rows; ++m) {
    if (m * kScale - 0.5 >= row) mask.row(m).setTo(255);
  }
  return mask;
}

HeadAgreement NoBoundaries(const RobotParams& p) {
  HeadAgreement none;
  for (HeadCheck* check : {&none.down, &none.up}) {
    check->rows_px.assign(p.width, std::nan(""));
    check->verdicts.assign(p.width, HeadVerdict::kNone);
  }
  return none;
}

int Finite(const std::vector<double>& rows) {
  int n = 0;
  for (double r : rows) n += std::isfinite(r);
  return n;
}

TEST(FloorEndRowsTest, ReadsTheBorderAboveTheLastFloorRowOfEachColumn) {
  // 4 x 6 mask at 1/2 for an 8 x 12 image.
  cv::Mat mask(6, 4, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 3, 1, 3)).setTo(255);  // column 0: mask rows 3..5 floor = image rows 6..11
  mask.col(2).setTo(255);                 // column 2: floor to the top (no end)
  mask.at<uchar>(5, 3) = 255;             // column 3: mask row 5 = image rows 10, 11
  const std::vector<double> rows = FloorEndRows(mask, 8, 2, 0);
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_DOUBLE_EQ(rows[0], 5.5);  // the border between image rows 5 and 6
  EXPECT_DOUBLE_EQ(rows[1], 5.5);
  EXPECT_TRUE(std::isnan(rows[2]));  // column 1: bottom not floor
  EXPECT_TRUE(std::isnan(rows[4]));
  EXPECT_DOUBLE_EQ(rows[7], 9.5);
  // A margin of one mask row moves each end two image rows nearer.
  EXPECT_DOUBLE_EQ(FloorEndRows(mask, 8, 2, 1)[0], 7.5);
  EXPECT_THROW(FloorEndRows(mask, 10, 2, 0), InputError);  // 10 columns need a 5-column mask
  EXPECT_THROW(FloorEndRows(cv::Mat(), 8, 2, 0), InputError);
}

TEST(SeenFloorTest, BothHeadsSeeingFloorUpToAWallBaseAgree) {
  const RobotParams p = TwoHeads();
  const double down_base = RowOf(p, p.down, 1.5, 0.0), up_base = RowOf(p, p.up, 1.5, 0.0);
  const HeadAgreementChecker checker(p);
  const SeenFloor seen = FindSeenFloor(checker, NoBoundaries(p), MaskFloorBelow(p, down_base),
                                       MaskFloorBelow(p, up_base), kScale, SeenFloorOptions{});
  // The down head's outermost columns fall outside the up head's image.
  EXPECT_GE(Finite(seen.down_rows_px), p.width - 8);
  EXPECT_EQ(Finite(seen.up_rows_px), p.width);
  // Each end lies within a mask row of the base, then one mask row nearer.
  EXPECT_NEAR(seen.down_rows_px[320], down_base + kScale, kScale);
  EXPECT_GT(seen.down_rows_px[320], down_base);
  EXPECT_NEAR(seen.up_rows_px[320], up_base + kScale, kScale);
}

TEST(SeenFloorTest, FloorEndingAboveTheFloorClearsNothing) {
  const RobotParams p = TwoHeads();
  const HeadAgreementChecker checker(p);
  // A dark baseboard taken for floor: floor ends at its top, 3 or 8 cm up the
  // wall. The down head's end is then the floor point 1.5 * 0.09 / 0.06 =
  // 2.25 m away (13.5 m, beyond its horizon, for 8 cm), the up head's 1.875 m.
  for (double top_m : {0.03, 0.08}) {
    const SeenFloor seen = FindSeenFloor(checker, NoBoundaries(p), MaskFloorBelow(p, RowOf(p, p.down, 1.5, top_m)),
                                         MaskFloorBelow(p, RowOf(p, p.up, 1.5, top_m)), kScale, SeenFloorOptions{});
    EXPECT_EQ(Finite(seen.down_rows_px), 0) << top_m;
    EXPECT_EQ(Finite(seen.up_rows_px), 0) << top_m;
  }
}

TEST(SeenFloorTest, ColumnsWithABoundaryOrARejectedOneClearNothingHere) {
  const RobotParams p = TwoHeads();
  const double down_base = RowOf(p, p.down, 1.5, 0.0), up_base = RowOf(p, p.up, 1.5, 0.0);
  HeadAgreement boundaries = NoBoundaries(p);
  for (int u = 100; u < 200; ++u) {
    boundaries.down.verdicts[u] = HeadVerdict::kRejected;
    boundaries.up.verdicts[u] = HeadVerdict::kAgreed;  // its hit ray clears, not this
  }
  const HeadAgreementChecker checker(p);
  const SeenFloor seen = FindSeenFloor(checker, boundaries, MaskFloorBelow(p, down_base), MaskFloorBelow(p, up_base),
                                       kScale, SeenFloorOptions{});
  for (int u = 100; u < 200; ++u) {
    EXPECT_TRUE(std::isnan(seen.down_rows_px[u])) << u;
    EXPECT_TRUE(std::isnan(seen.up_rows_px[u])) << u;
  }
  EXPECT_TRUE(std::isfinite(seen.down_rows_px[320]));
  SeenFloorOptions off;
  off.enabled = false;
  EXPECT_EQ(Finite(FindSeenFloor(checker, NoBoundaries(p), MaskFloorBelow(p, down_base), MaskFloorBelow(p, up_base),
                                 kScale, off)
                       .down_rows_px),
            0);
}

}  // namespace
}  // namespace rovio
