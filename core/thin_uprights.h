#pragma once

// Thin uprights: the legs of chairs, desks and stands. A grey metal leg on a
// grey carpet passes the floor model's colour test, so the weak-edge search
// (core/edge_boundary.h) sees floor above its base and drops the base as a
// mark on the floor; the column then reads the wall behind the leg. The leg's
// silhouette still tells it apart from a mark: two near-vertical edges of
// opposite sign (its left and right sides) a few pixels apart that rise from
// the same row and stop there, with floor below them. A line on the floor
// is straight in the image, so it does not stop in the middle of the floor,
// and one that recedes from the robot looks vertical only within a
// centimetre or two of the camera's axis.

#include <opencv2/core.hpp>

#include <vector>

namespace rovio {

struct ThinUprightOptions {
  bool enabled = true;
  int min_side_px = 16;            // shortest side (rows) that counts
  double max_slope = 0.15;         // a side leans at most this many px per row (8.5 degrees)
  double max_line_residual_px = 0.42;  // and its pixels keep this close (RMS) to a straight line
  double side_gradient_ratio = 2.0;  // a side pixel's |dx| is at least this times its |dy|
  int min_width_px = 2;            // the two sides' columns differ by this much ...
  int max_width_px = 64;           // ... up to this much
  int bottom_tolerance_px = 3;     // the two sides end within this many rows of each other
  int floor_below_px = 6;          // the floor model must say floor this far below the bottom
  int max_gap_rows = 8;            // a side goes on across this many rows without a side pixel
  // A side with no partner: the columns this close to it (0: pairs only).
  int single_side_px = 8;
};

struct ThinUpright {
  int left_u = 0;   // columns of the two sides (left_u < right_u)
  int right_u = 0;
  int bottom_row = 0;  // the lower of the two sides' last rows
};

// The thin uprights of an edge map: `edges` (CV_8UC1, 255 = edge pixel), its
// Sobel derivatives `dx`, `dy` (CV_16SC1) and the floor model's mask at
// 1 / mask_scale (255 = floor). Sides ending in the image's last
// floor_below_px rows are not used (nothing below them to tell).
std::vector<ThinUpright> FindThinUprights(const cv::Mat& edges, const cv::Mat& dx, const cv::Mat& dy,
                                          const cv::Mat& floor_mask, int mask_scale,
                                          const ThinUprightOptions& options = {});

// Per column the bottom row of the thin upright that covers it (the lowest
// when two overlap), -1 where none does. Columns outside [0, width) are cut.
std::vector<int> ThinUprightBottoms(const std::vector<ThinUpright>& uprights, int width);

}  // namespace rovio
