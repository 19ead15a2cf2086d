#pragma once

// Free space only where it was seen. A ray to an obstacle's base clears the
// floor up to it; a column where no base was found clears nothing by itself
// (it would clear to the maximum range, through a wall whose base was missed).
// The floor model says how far such a column does see floor: its mask, walked
// up from the bottom of the image, ends where something else begins. Where
// floor ends at an edge above the floor (the top of a dark baseboard the floor
// model took for carpet), the two heads' ends are different floor points, so
// each head's end is projected into the other's image (head agreement, with the
// mask's coarse rows as noise) and a column clears only as far as both heads
// agree that floor reaches. A column whose boundary was rejected clears
// nothing.

#include <opencv2/core.hpp>
#include <vector>

#include "core/head_agreement.h"

namespace rovio {

struct SeenFloorOptions {
  bool enabled = true;  // false: columns without a boundary clear nothing
  // The end is moved this many mask rows towards the robot: the mask's last
  // floor row may hold the obstacle's base.
  int margin_mask_rows = 1;
};

// Per column of the full image (`width` columns): the row where the floor seen
// from the bottom ends, from the floor model's `mask` at 1 / `scale` (CV_8UC1,
// 255 = floor), moved `margin_mask_rows` mask rows down (nearer); NaN where the
// column's bottom is not floor or it is floor up to the top. InputError for an
// empty mask or a width the mask does not cover.
std::vector<double> FloorEndRows(const cv::Mat& mask, int width, int scale, int margin_mask_rows);

struct SeenFloor {
  // Per column of each head's image: the row up to which the column is seen
  // to be floor, where it has no boundary and both heads agree; NaN elsewhere.
  std::vector<double> down_rows_px;
  std::vector<double> up_rows_px;
  HeadAgreement check;  // what the agreement said of the floor ends
};

// `down` and `up`: the head check of each head's boundaries (a column clears
// only where its verdict is kNone: no boundary found); the masks are those of
// the weak-edge search (EdgeBoundary::floor_mask) at 1 / `scale`.
SeenFloor FindSeenFloor(const HeadAgreementChecker& checker, const HeadAgreement& boundaries, const cv::Mat& down_mask,
                        const cv::Mat& up_mask, int scale, const SeenFloorOptions& options);

}  // namespace rovio
