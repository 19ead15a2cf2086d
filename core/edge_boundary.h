#pragma once

// Obstacle finding by edges, the second paper's method (section II): a 7 x 7
// Gaussian, grey, Canny with MATLAB's thresholds 0.25 (high) and 0.09 (low),
// then per column the lowest (bottom-most) edge pixel: the base of the nearest
// obstacle. The low head sees carpet edges right in front of the robot, so
// edges in its lowest rows can be ignored (a false-edge cut-off). With both
// heads at one pose the lowest edge of the UP image is searched for in the
// DOWN image within a signed row-shift window ("stereo distancing").
//
// MATLAB's thresholds. edge(I, 'canny', [low high]) first smooths I with a
// Gaussian of sigma sqrt(2) (its derivative-of-Gaussian filter), divides the
// gradient magnitude by its largest value in the image, and keeps pixels whose
// normalised magnitude is > high, plus those > low connected to them. cv::Canny
// takes absolute thresholds on its own Sobel gradient instead. So we compute
// the Sobel derivatives once (aperture 3, as cv::Canny uses), take the largest
// L2 magnitude M over the image, and call cv::Canny on those same derivatives
// with thresholds fraction * M and L2 magnitudes: the strict comparisons then
// match MATLAB's rule exactly (up to the two filters' different shapes and
// non-maximum suppression details). MATLAB's internal smoothing is reproduced
// by a second Gaussian blur (matlab_sigma_px, 0 to skip). The paper gives no
// sigma for its 7 x 7 Gaussian; blur_sigma_px = 0 uses OpenCV's rule for the
// kernel size (1.4 px for 7 x 7; MATLAB's fspecial default would be 0.5).
// All these values are options. docs/obstacle_finding.md has the details.
//
// Reported rows are OpenCV pixel coordinates (pixel centres at integers, v
// down). An edge pixel's row is where the gradient peaks, i.e. where the image
// changes from obstacle to floor: it estimates the renderer's continuous
// ColumnTruth::row_px directly (no half-pixel offset). With subpixel (default)
// the row is refined by a parabola through the gradient magnitude at the rows
// above, at and below the edge pixel.

#include <opencv2/core.hpp>

#include <vector>

#include "core/floor_segmentation.h"
#include "core/robot_params.h"
#include "core/thin_uprights.h"

namespace rovio {

// What the gradient is taken of.
enum class EdgeChannels {
  kGrey,  // the paper's: the grey image
  // Per pixel the B, G or R channel with the largest gradient (the common
  // simplification of Di Zenzo's multi-channel gradient): an obstacle whose grey
  // level is close to the carpet's but whose hue is not (cardboard on a
  // grey-purple carpet, in contact shadow) still gives an edge.
  kLargestChannel,
};

struct EdgeDetectionOptions {
  EdgeChannels channels = EdgeChannels::kGrey;
  int blur_size_px = 7;        // the paper's 7 x 7 Gaussian (odd; 1 = none)
  double blur_sigma_px = 0.0;  // 0: OpenCV's rule for blur_size_px
  double matlab_sigma_px = 1.4142135623730951;  // MATLAB edge()'s own smoothing; 0 = none
  double high_threshold = 0.25;  // fraction of the largest gradient magnitude
  double low_threshold = 0.09;
  bool subpixel = true;
};

// Gradient magnitudes are those of a 3 x 3 Sobel on the smoothed 8-bit grey
// image: a step of c grey levels gives 4 c.
struct EdgeMap {
  cv::Mat edges;   // CV_8UC1, 255 = edge
  cv::Mat dx, dy;  // CV_16SC1 Sobel derivatives of the smoothed grey image, times kEdgeGreyScale
  double max_magnitude = 0.0;  // largest L2 gradient magnitude; 0 for a uniform image (no edges)
  double low_abs = 0.0;        // the absolute thresholds (cv::Canny got them times kEdgeGreyScale)
  double high_abs = 0.0;
};

// Grey levels are scaled by this into CV_16S before smoothing, so that the
// blurs keep 1/16 of a grey level (MATLAB works in double).
inline constexpr double kEdgeGreyScale = 16.0;

// Edges of a CV_8UC3 (BGR) or CV_8UC1 image. Throws InputError on an empty image,
// another type or bad options.
EdgeMap DetectEdges(const cv::Mat& image, const EdgeDetectionOptions& options = {});

// Per column: the lowest edge row at or above row (height - 1 - ignore_bottom_rows)
// (subpixel if asked, from the edge map's gradient), NaN when the column has none.
std::vector<double> LowestEdgeRows(const EdgeMap& edges, int ignore_bottom_rows, bool subpixel);

// Weak contacts. MATLAB's thresholds are fractions of the image's strongest
// gradient, so a bright wall above a dark baseboard, or a white board, raises
// them above the contrast of an obstacle's base on the carpet (a grey bin on
// blue carpet: gradient 29 against a threshold of 56). With these options a
// second Canny on the same derivatives takes thresholds from the floor itself:
// the `high_quantile` and `low_quantile` of the gradient magnitude over the
// floor sample (the floor segmentation's rectangle at the bottom centre), when
// they are lower than the paper's. Its extra edges are as strong as the
// carpet's strongest texture, so one counts only where the floor model says
// that the image `above_px` and 2 `above_px` above it is not floor (a carpet blotch, a tile's
// grout, a plank's seam have floor on both sides). The floor model is the
// floor segmentation's (FloorSegmentationOptions, sizes for the full image) on
// the image shrunk `mask_scale` times (it only has to say what lies above an
// edge). Edges the paper's thresholds find are taken as they are.
struct WeakEdgeOptions {
  bool enabled = false;  // the paper: off
  double high_quantile = 0.999;
  double low_quantile = 0.95;
  int above_px = 6;
  int mask_scale = 4;
  // Also the paper's own edges count only with something other than floor
  // above them: a tiled floor's grout and a plank's seam pass the paper's
  // thresholds and have floor on both sides.
  bool check_strong_edges = true;
  FloorSegmentationOptions floor = RobustFloorSegmentation();
  // An edge with floor above it still counts at the foot of a thin upright (a
  // leg the floor model takes for floor, core/thin_uprights.h).
  ThinUprightOptions uprights;
};

struct EdgeBoundaryOptions {
  EdgeDetectionOptions edges;
  WeakEdgeOptions weak;
  // False-edge cut-off: edges in this many rows at the bottom of the image are
  // ignored (the paper does this for the low head; it gives no value).
  int ignore_bottom_rows = 0;
};

struct EdgeBoundary {
  std::vector<double> row_px;  // per column, NaN where no edge
  EdgeMap edges;
  // With weak edges: the floor model's mask at 1 / mask_scale (255 = floor),
  // which also says how far each column sees floor, and the weak search's edge
  // map (the boundaries' own edges); empty otherwise.
  cv::Mat floor_mask;
  cv::Mat weak_edges;
};

EdgeBoundary FindEdgeBoundary(const cv::Mat& image, const EdgeBoundaryOptions& options = {});

// What a weak-edge search found, for overlays and tests.
struct WeakEdgeRows {
  std::vector<double> row_px;  // per column, NaN where none
  cv::Mat weak_edges;          // CV_8UC1, 255 = edge of the floor-relative Canny
  cv::Mat floor_mask;          // the floor model's mask at 1 / mask_scale, 255 = floor
  double low_abs = 0.0;        // its thresholds (Sobel units of 8-bit grey)
  double high_abs = 0.0;
};

// Per column the lowest edge of `edges` (the paper's) or of the weak search
// with something other than floor above it (see WeakEdgeOptions), at or above
// row height - 1 - ignore_bottom_rows. `image` is the one `edges` came from.
WeakEdgeRows LowestContactRows(const cv::Mat& image, const EdgeMap& edges, int ignore_bottom_rows,
                               const WeakEdgeOptions& options, bool subpixel);

struct StereoEdgeOptions {
  EdgeDetectionOptions edges;
  int up_ignore_bottom_rows = 0;  // cut-off for the up image's lowest edges
  // The down image's edge is searched in rows row_up + min_shift_px ...
  // row_up + max_shift_px, in that order, and the first edge found is taken.
  // The shift row_down - row_up is signed: our robots' up head is pitched less,
  // so the same floor point is higher (smaller row) in the down image and the
  // shifts are negative. With our robots min_shift_px is the near end of the
  // window (the top, in the down image), as in the paper, which starts from the
  // closest obstacle's shift: the search meets the obstacle's base before the
  // carpet below it. The defaults cover floor points from where the up head
  // first sees the floor to 6 m ahead of rovio-a (-182 ... -47) and rovio-b
  // (-181 ... -56) (StereoShiftRange with a 4 px margin, widened a little);
  // derive them with StereoShiftRange for another robot.
  int min_shift_px = -185;
  int max_shift_px = -45;
};

struct StereoEdgeMatch {
  std::vector<double> row_up_px;    // lowest edge of the up image (NaN: none)
  std::vector<double> row_down_px;  // the matched edge of the down image (NaN: no match)
  std::vector<double> shift_px;     // row_down_px - row_up_px (NaN: no match)
  EdgeMap up_edges;
  EdgeMap down_edges;
};

// Both images of one pose, the same size. Throws InputError on bad images, size
// mismatch or min_shift_px > max_shift_px.
StereoEdgeMatch MatchStereoEdges(const cv::Mat& up_image, const cv::Mat& down_image,
                                 const StereoEdgeOptions& options = {});

struct ShiftRange {
  int min_px = 0;
  int max_px = 0;
};

// The signed row shift row_down - row_up of floor points straight ahead between
// near_m and far_m from the robot's rotation centre (flat-floor model,
// camera_model.h's FlatFloorRow, lens distortion ignored), widened by margin_px
// on each side and rounded outwards. Only the part both heads see below their
// horizon counts; throws InputError when near_m >= far_m or no such point exists.
ShiftRange StereoShiftRange(const RobotParams& params, double near_m, double far_m, double margin_px = 4.0);

}  // namespace rovio
