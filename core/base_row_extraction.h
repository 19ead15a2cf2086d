#pragma once

// The obstacle's base row in a calibration frame (an obstacle face square ahead
// at a known distance): core's edge finder (the second paper's lowest Canny
// edge, core/edge_boundary.h) over the central columns, a robust line through
// them (a real photograph's base is seldom exactly level), and that line's row
// at the centre column. A
// frame whose central columns show no clean, straight edge is rejected with the
// reason, never guessed at: the fits downstream trust every row they get.

#include <opencv2/core.hpp>

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/edge_boundary.h"
#include "core/robot_params.h"

namespace rovio {

struct BaseRowOptions {
  // Columns searched: this many either side of the centre column. The face's
  // base is a horizontal line; over +-32 px the lens bows it by < 0.05 px.
  int half_width_px = 32;
  // A clean edge: at least this fraction of those columns has an edge ...
  double min_edge_fraction = 0.8;
  // ... their rows lie on a line (Theil-Sen): robust spread (1.4826 x median
  // absolute deviation) about it at most this many pixels ...
  double max_spread_px = 1.5;
  // ... that slopes at most this many rows per column (about 6 deg; a face
  // square ahead with a level camera has a level base).
  double max_slope = 0.1;
  // A base this close to the bottom of the image is the image's edge or the
  // obstacle's face running out of the frame, not a base in view.
  int min_rows_above_bottom = 8;
  // The floor must show below the base: the mean chromaticity (r, g) / (r + g +
  // b), which shading and contact shadows leave alone, of a strip of rows just
  // below the edge and of the floor at the bottom of the image may differ by at
  // most this much. An edge higher up (a box's top against the wall, when its
  // base makes no edge) has the obstacle's face below it.
  double max_floor_chroma_difference = 0.03;
  // A base is a step between two surfaces: the median gradient at the edge
  // pixels, as the grey-level step it implies, must be at least this. (The
  // edge finder's thresholds are fractions of the image's largest gradient, so
  // a frame without a strong edge turns shading into edges.)
  double min_contrast_grey = 6.0;
  EdgeBoundaryOptions edges;
};

struct BaseRow {
  std::string frame_id;
  std::string image;  // path as read
  Head head = Head::kDown;
  double distance_m = std::numeric_limits<double>::quiet_NaN();  // from this frame's camera centre
  int step = -1;           // the calibration distance index (pairs the two heads)
  std::string split;       // train | test | "" (none)
  std::string obstacle;    // board | box | ""
  double row_px = std::numeric_limits<double>::quiet_NaN();     // the line's row at column_px, NaN when rejected
  double column_px = std::numeric_limits<double>::quiet_NaN();  // centre column searched
  double spread_px = std::numeric_limits<double>::quiet_NaN();  // robust spread of the rows about their line
  double slope = std::numeric_limits<double>::quiet_NaN();      // of that line, rows per column
  double edge_fraction = 0.0;  // of the central columns with an edge
  double contrast_grey = std::numeric_limits<double>::quiet_NaN();  // median step at the edge, grey levels
  double floor_chroma_difference = std::numeric_limits<double>::quiet_NaN();  // below the edge vs the bottom
  bool ok = false;
  std::string reason;  // why rejected ("" when ok)
};

// Base row of one image around `centre_column` (NaN: the image's centre).
// InputError for an image the edge finder rejects (empty, wrong type).
BaseRow ExtractBaseRow(const cv::Mat& image, double centre_column, const BaseRowOptions& options = {});

// Every calibration frame of the dataset (set "calibration", with head and
// distance_m). InputError naming the image for an unreadable image or one of
// another size than width x height. `progress` (may be empty) gets one line
// every few frames.
std::vector<BaseRow> ExtractCalibrationBaseRows(const Dataset& dataset, int width, int height, double centre_column,
                                                const BaseRowOptions& options = {},
                                                const std::function<void(const std::string&)>& progress = {});

}  // namespace rovio
