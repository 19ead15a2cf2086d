#pragma once

// Obstacle finding by floor segmentation, the first paper's "carpet finder"
// (section II.B): the bottom centre of the image is assumed to be free floor;
// its colours are learnt from a sample rectangle there, every pixel is
// classified floor / not floor, small holes are closed, small floor blobs are
// dropped, and each column is walked up from the bottom row to the first
// non-floor pixel: the base of the nearest obstacle in that direction.
//
// Three colour models are offered (FloorColorModel):
//  - kMinMax (the paper): per-channel min..max of the sample, nothing more;
//  - kPercentile: per-channel robust percentile range, widened by a tolerance;
//  - kGaussian: mean and covariance of the sample, Mahalanobis threshold.
// Both robust models may forgive shadows: a colour counts as floor when it is a
// floor colour darkened towards black by up to max_shadow (a fraction of its
// encoded value; in Lab towards L* = -16, which keeps a* / (L* + 16) and
// b* / (L* + 16), i.e. the chromaticity, of a darkened colour).
// RobustFloorSegmentation() gives the recommended shadow- and noise-tolerant
// set-up: Lab, Gaussian within 3.5 sigma, shadows down to 85 % forgiven, a
// closing instead of the dilation. docs/obstacle_finding.md documents every
// option and how the variants compare on the synthetic worlds.
//
// Reported row (FloorBoundary::row_px): the continuous row where floor ends,
// in OpenCV pixel coordinates (pixel centres at integers, v down). If the first
// non-floor pixel walking up column u is at row v, the floor ends at the border
// between pixel rows v and v + 1, i.e. row v + 0.5. A dilation by a k x k square
// (FloorMorphology::kDilate) grows the floor upwards by k / 2 rows; with
// compensate_dilation (default) the row is moved back down by that amount, so
// that the row estimates the renderer's ColumnTruth::row_px without bias.

#include <opencv2/core.hpp>

#include <vector>

namespace rovio {

enum class FloorColorSpace {
  kBgr,  // the camera's channels (the paper's RGB)
  kHsv,  // OpenCV 8-bit HSV (H 0..180, no wrap-around: poor for reddish floors)
  kLab,  // OpenCV 8-bit CIE Lab (L scaled to 0..255, a and b offset by 128)
};

enum class FloorColorModel {
  kMinMax,      // the paper: per-channel min..max over the sample
  kPercentile,  // per-channel [p, 100 - p] percentiles, widened by tolerances
  kGaussian,    // Mahalanobis distance to the sample's mean and covariance
};

enum class FloorMorphology {
  kNone,
  kDilate,  // the paper: dilate the floor mask (closes holes, grows the floor)
  kClose,   // dilate then erode: closes the same holes without moving the boundary
};

struct FloorSegmentationOptions {
  // The sample rectangle: centred horizontally, its bottom edge
  // sample_bottom_margin_px above the image's bottom edge.
  // The paper gives no size; 240 x 80 covers several blobs of a patterned
  // carpet (a smaller sample misses some of its colours). For a 320 x 240
  // image halve them.
  int sample_width_px = 240;
  int sample_height_px = 80;
  int sample_bottom_margin_px = 0;

  FloorColorSpace color_space = FloorColorSpace::kBgr;
  FloorColorModel model = FloorColorModel::kMinMax;

  // kPercentile: fraction (percent) of the sample trimmed at each end of each
  // channel, and the widening of the range in channel units (8-bit).
  double trim_percent = 1.0;
  double tolerance = 6.0;
  // kPercentile and kGaussian: a floor colour darkened by up to this fraction
  // (towards black, see the header comment) is still floor: contact shadows.
  double max_shadow = 0.0;
  // kGaussian: largest Mahalanobis distance of a floor colour.
  double max_mahalanobis = 3.5;

  FloorMorphology morphology = FloorMorphology::kDilate;
  int morphology_size_px = 3;  // square structuring element, odd; 1 = none
  bool compensate_dilation = true;  // see the header comment

  // Non-floor components of at most this many pixels are turned into floor
  // (noise specks the morphology did not close). 0 = none (the paper).
  int max_hole_px = 0;
  // Floor components (8-connected) smaller than this are dropped (the paper: 80).
  int min_floor_component_px = 80;
};

// The paper's method (the defaults of FloorSegmentationOptions).
FloorSegmentationOptions PaperFloorSegmentation();
// The shadow- and noise-tolerant variant.
FloorSegmentationOptions RobustFloorSegmentation();

// What the sample says floor looks like, in the options' colour space.
struct FloorColorStats {
  cv::Scalar low;   // kMinMax/kPercentile: inclusive per-channel range (shadow
  cv::Scalar high;  // allowance included), what cv::inRange gets
  cv::Vec3d mean;                  // kGaussian: the sample's mean and the inverse
  cv::Matx33d inverse_covariance;  // of its covariance (1/n) plus one unit^2 on the diagonal
};

struct FloorBoundary {
  // Per column: row where the floor seen from the bottom row ends (see the header
  // comment). NaN when the column's bottom pixel is not floor or the column is
  // floor all the way up.
  std::vector<double> row_px;
  cv::Mat floor_mask;  // CV_8UC1, 255 = floor, after morphology and blob removal
  cv::Rect sample;     // the sample rectangle used
  FloorColorStats stats;
};

// Runs the whole method on a CV_8UC3 BGR image. Throws InputError on an empty or
// non-BGR image, bad options, or a sample rectangle that does not fit.
FloorBoundary SegmentFloor(const cv::Mat& bgr, const FloorSegmentationOptions& options = {});

// The steps, for tests and overlays.
cv::Rect FloorSampleRect(const cv::Size& image_size, const FloorSegmentationOptions& options);
cv::Mat ConvertFloorColorSpace(const cv::Mat& bgr, FloorColorSpace space);
FloorColorStats FitFloorColors(const cv::Mat& converted, const cv::Rect& sample,
                               const FloorSegmentationOptions& options);
cv::Mat ClassifyFloorPixels(const cv::Mat& converted, const FloorColorStats& stats,
                            const FloorSegmentationOptions& options);  // 255 = floor
void CleanFloorMask(cv::Mat& mask, const FloorSegmentationOptions& options);
// Per column, walking up from the bottom row: the border row v + 0.5 above the
// last floor pixel (plus row_offset_px), NaN as in FloorBoundary::row_px.
std::vector<double> FloorBoundaryRows(const cv::Mat& mask, double row_offset_px = 0.0);

}  // namespace rovio
