#include "core/base_row_extraction.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/segments.h"
#include "core/text_format.h"

namespace rovio {
namespace {

// 1.4826 x the median absolute deviation from the median: the standard
// deviation for Gaussian rows, untouched by a few stray edges.
double RobustSpread(const std::vector<double>& values, double median) {
  std::vector<double> deviations;
  deviations.reserve(values.size());
  for (double v : values) deviations.push_back(std::abs(v - median));
  return 1.4826 * MedianOfFinite(std::move(deviations));
}

struct BaseLine {
  double row_at_centre = 0.0;
  double slope = 0.0;  // rows per column
  double spread_px = 0.0;  // robust spread of the rows about the line
};

// Theil-Sen line through (column, row): the median of the pairwise slopes,
// then the median intercept. A base seen a little askew (an obstacle not quite
// square, a camera with some roll) is a sloping line, not a flat run; a few
// stray edges do not move a median.
BaseLine FitBaseLine(const std::vector<double>& columns, const std::vector<double>& rows, double centre) {
  std::vector<double> slopes;
  slopes.reserve(columns.size() * (columns.size() - 1) / 2);
  for (size_t i = 0; i < columns.size(); ++i) {
    for (size_t j = i + 1; j < columns.size(); ++j) {
      if (columns[j] != columns[i]) slopes.push_back((rows[j] - rows[i]) / (columns[j] - columns[i]));
    }
  }
  BaseLine line;
  line.slope = slopes.empty() ? 0.0 : MedianOfFinite(std::move(slopes));
  std::vector<double> intercepts;
  for (size_t i = 0; i < columns.size(); ++i) intercepts.push_back(rows[i] - line.slope * (columns[i] - centre));
  line.row_at_centre = MedianOfFinite(intercepts);
  std::vector<double> residuals;
  for (double b : intercepts) residuals.push_back(b - line.row_at_centre);
  line.spread_px = RobustSpread(residuals, 0.0);
  return line;
}

// Mean chromaticity (r, g) / (r + g + b) of rows [top, bottom] and columns
// [first, last] of a BGR image.
cv::Vec2d MeanChromaticity(const cv::Mat& image, int top, int bottom, int first, int last) {
  const cv::Scalar mean = cv::mean(image(cv::Range(top, bottom + 1), cv::Range(first, last + 1)));
  const double sum = mean[0] + mean[1] + mean[2];
  if (!(sum > 0.0)) return cv::Vec2d(1.0 / 3.0, 1.0 / 3.0);
  return cv::Vec2d(mean[2] / sum, mean[1] / sum);
}

// A 3 x 3 Sobel turns a step of c grey levels into a gradient of 4 c.
constexpr double kSobelStepGain = 4.0;

// Strips (rows) compared by the floor check.
constexpr int kStripGapPx = 4;     // rows skipped below the edge (its blur)
constexpr int kStripHeightPx = 6;  // rows averaged

}  // namespace

BaseRow ExtractBaseRow(const cv::Mat& image, double centre_column, const BaseRowOptions& options) {
  const EdgeBoundary boundary = FindEdgeBoundary(image, options.edges);
  BaseRow base;
  const int width = image.cols;
  if (!std::isfinite(centre_column)) centre_column = 0.5 * (width - 1);
  base.column_px = centre_column;
  const int centre = static_cast<int>(std::lround(centre_column));
  const int first = std::max(0, centre - options.half_width_px);
  const int last = std::min(width - 1, centre + options.half_width_px);
  std::vector<double> edge_columns, rows, contrasts;
  for (int u = first; u <= last; ++u) {
    if (!std::isfinite(boundary.row_px[u])) continue;
    edge_columns.push_back(u);
    rows.push_back(boundary.row_px[u]);
    const int v = std::clamp(static_cast<int>(std::lround(boundary.row_px[u])), 0, image.rows - 1);
    const double gx = boundary.edges.dx.at<short>(v, u), gy = boundary.edges.dy.at<short>(v, u);
    contrasts.push_back(std::hypot(gx, gy) / (kSobelStepGain * kEdgeGreyScale));
  }
  const int columns = last - first + 1;
  base.edge_fraction = static_cast<double>(rows.size()) / columns;
  if (base.edge_fraction < options.min_edge_fraction) {
    base.reason = "no clean edge: only " + std::to_string(rows.size()) + " of the " + std::to_string(columns) +
                  " central columns have an edge (needs " + FixedDigits(100.0 * options.min_edge_fraction, 0) + " %)";
    return base;
  }
  const BaseLine line = FitBaseLine(edge_columns, rows, centre_column);
  const double median = line.row_at_centre;
  base.spread_px = line.spread_px;
  base.slope = line.slope;
  if (base.spread_px > options.max_spread_px) {
    base.reason = "no clean edge: the central columns' lowest edges spread " + FixedDigits(base.spread_px, 1) +
                  " px about their best line (at most " + FixedDigits(options.max_spread_px, 1) +
                  "): not one straight base";
    return base;
  }
  if (std::abs(base.slope) > options.max_slope) {
    base.reason = "no clean edge: the lowest edge slopes " + FixedDigits(base.slope, 3) + " rows per column (at most " +
                  FixedDigits(options.max_slope, 3) + "): not the base of a face square ahead";
    return base;
  }
  base.contrast_grey = MedianOfFinite(contrasts);
  if (base.contrast_grey < options.min_contrast_grey) {
    base.reason = "no clean edge: the lowest edge (row " + FixedDigits(median, 1) + ") is a step of only " +
                  FixedDigits(base.contrast_grey, 1) + " grey levels (at least " + FixedDigits(options.min_contrast_grey, 1) + ")";
    return base;
  }
  if (median > image.rows - 1 - options.min_rows_above_bottom) {
    base.reason = "no clean edge: the lowest edge is at row " + FixedDigits(median, 1) + ", the bottom of the image " +
                  "(the base is not in view)";
    return base;
  }
  if (image.channels() == 3) {
    const int bottom_last = image.rows - 1 - kStripGapPx, bottom_first = bottom_last - kStripHeightPx + 1;
    const int below_first = static_cast<int>(std::ceil(median)) + kStripGapPx;
    const int below_last = below_first + kStripHeightPx - 1;
    if (below_last < bottom_first) {  // else the strip below the edge is the bottom itself
      const cv::Vec2d below = MeanChromaticity(image, below_first, below_last, first, last);
      const cv::Vec2d floor = MeanChromaticity(image, bottom_first, bottom_last, first, last);
      base.floor_chroma_difference = cv::norm(below - floor);
      if (base.floor_chroma_difference > options.max_floor_chroma_difference) {
        base.reason = "no clean edge: below the lowest edge (row " + FixedDigits(median, 1) + ") is not the floor seen at " +
                      "the bottom of the image (chromaticity differs by " + FixedDigits(base.floor_chroma_difference, 3) +
                      ", at most " + FixedDigits(options.max_floor_chroma_difference, 3) + ")";
        return base;
      }
    }
  }
  base.row_px = median;
  base.ok = true;
  return base;
}

std::vector<BaseRow> ExtractCalibrationBaseRows(const Dataset& dataset, int width, int height, double centre_column,
                                                const BaseRowOptions& options,
                                                const std::function<void(const std::string&)>& progress) {
  const std::vector<const Frame*> frames = dataset.FramesOfSet("calibration");
  std::vector<BaseRow> rows;
  rows.reserve(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& frame = *frames[i];
    const std::string path = dataset.PathOf(frame.image);
    if (!frame.head || !frame.distance_m) {
      throw InputError(dataset.dir + "/manifest.json", "frames." + frame.id,
                       "a calibration frame needs \"head\" and \"distance_m\"");
    }
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(path, "", "cannot read the image (frame " + frame.id + ")");
    if (image.cols != width || image.rows != height) {
      throw InputError(path, "", "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                     " but the camera is " + std::to_string(width) + "x" + std::to_string(height));
    }
    BaseRow base = ExtractBaseRow(image, centre_column, options);
    base.frame_id = frame.id;
    base.image = path;
    base.head = *frame.head;
    base.distance_m = *frame.distance_m;
    base.step = frame.step.value_or(-1);
    base.split = frame.split.value_or("");
    base.obstacle = frame.obstacle.value_or("");
    rows.push_back(std::move(base));
    if (progress && ((i + 1) % 14 == 0 || i + 1 == frames.size())) {
      progress("calibrate: base rows of " + std::to_string(i + 1) + "/" + std::to_string(frames.size()) + " frames");
    }
  }
  return rows;
}

}  // namespace rovio
