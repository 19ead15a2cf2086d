#include "core/edge_boundary.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include "core/camera_model.h"
#include "core/error.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Sobel 3 x 3 of a kEdgeGreyScale x 255 step is at most 4 * 4080 = 16320,
// well inside int16.
constexpr int kSobelAperture = 3;  // cv::Canny's default; DetectEdges hands it its own derivatives

[[noreturn]] void FailOption(const std::string& option, const std::string& problem) {
  throw InputError("", option, problem);
}

std::string Str(double value) {
  std::string s = std::to_string(value);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

void ValidateOptions(const EdgeDetectionOptions& o) {
  if (o.blur_size_px < 1 || o.blur_size_px % 2 == 0) {
    FailOption("edges.blur_size_px", "value " + Str(o.blur_size_px) + " must be odd and >= 1");
  }
  if (!std::isfinite(o.blur_sigma_px) || o.blur_sigma_px < 0.0) {
    FailOption("edges.blur_sigma_px", "value " + Str(o.blur_sigma_px) + " must be a finite number >= 0");
  }
  if (!std::isfinite(o.matlab_sigma_px) || o.matlab_sigma_px < 0.0 || o.matlab_sigma_px > 50.0) {
    FailOption("edges.matlab_sigma_px", "value " + Str(o.matlab_sigma_px) + " must be in [0, 50]");
  }
  if (!std::isfinite(o.high_threshold) || o.high_threshold <= 0.0 || o.high_threshold > 1.0) {
    FailOption("edges.high_threshold", "value " + Str(o.high_threshold) + " must be in (0, 1]");
  }
  if (!std::isfinite(o.low_threshold) || o.low_threshold < 0.0 || o.low_threshold > o.high_threshold) {
    FailOption("edges.low_threshold",
               "value " + Str(o.low_threshold) + " must be in [0, high_threshold = " + Str(o.high_threshold) + "]");
  }
}

void ValidateImage(const cv::Mat& image, const std::string& field) {
  if (image.empty()) throw InputError("", field, "empty image");
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    throw InputError("", field,
                     "expected an 8-bit BGR (CV_8UC3) or grey (CV_8UC1) image, got type " + std::to_string(image.type()) +
                         " with " + std::to_string(image.channels()) + " channel(s)");
  }
}

void ValidateCutOff(int ignore_bottom_rows, int height, const std::string& field) {
  if (ignore_bottom_rows < 0 || ignore_bottom_rows >= height) {
    FailOption(field, "value " + std::to_string(ignore_bottom_rows) + " must be in [0, " + std::to_string(height - 1) +
                          "] for an image " + std::to_string(height) + " rows high");
  }
}

void Blur(cv::Mat& image, const EdgeDetectionOptions& o) {
  if (o.blur_size_px > 1) {
    cv::GaussianBlur(image, image, cv::Size(o.blur_size_px, o.blur_size_px), o.blur_sigma_px, o.blur_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  if (o.matlab_sigma_px > 0.0) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), o.matlab_sigma_px, o.matlab_sigma_px, cv::BORDER_REPLICATE);
  }
}

// The grey image, or all channels for kLargestChannel, smoothed and scaled by
// kEdgeGreyScale into CV_16S.
cv::Mat Smoothed(const cv::Mat& image, const EdgeDetectionOptions& o) {
  cv::Mat scaled;
  if (image.channels() == 3 && o.channels == EdgeChannels::kLargestChannel) {
    // Three channels at the grey path's precision (blurring in 8 bits is
    // faster, but its rounding turns carpet tufts into edges), and the two
    // Gaussians as one: their variances add (sigma 2.0 for the defaults), with
    // a kernel of +-3 sigma (13 taps instead of 7 + 13; a third less time).
    image.convertTo(scaled, CV_16SC3, kEdgeGreyScale);
    const double paper_sigma =
        o.blur_size_px <= 1 ? 0.0
                            : (o.blur_sigma_px > 0.0 ? o.blur_sigma_px : 0.3 * ((o.blur_size_px - 1) * 0.5 - 1.0) + 0.8);
    const double sigma = std::sqrt(paper_sigma * paper_sigma + o.matlab_sigma_px * o.matlab_sigma_px);
    if (sigma > 0.0) {
      const int kernel = 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1;
      cv::GaussianBlur(scaled, scaled, cv::Size(kernel, kernel), sigma, sigma, cv::BORDER_REPLICATE);
    }
    return scaled;
  }
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  // Grey before blur: both are linear, so the order only changes rounding, and
  // blurring one channel is a third of the work.
  grey.convertTo(scaled, CV_16S, kEdgeGreyScale);
  Blur(scaled, o);
  return scaled;
}

// Per pixel the derivatives of the channel whose gradient is largest. Planar
// and branch-free, so that the compiler vectorises it.
void KeepLargestChannel(const cv::Mat& dx3, const cv::Mat& dy3, cv::Mat& dx, cv::Mat& dy) {
  cv::Mat x[3], y[3];
  cv::split(dx3, x);
  cv::split(dy3, y);
  dx.create(dx3.size(), CV_16SC1);
  dy.create(dy3.size(), CV_16SC1);
  for (int v = 0; v < dx3.rows; ++v) {
    const short *x0 = x[0].ptr<short>(v), *x1 = x[1].ptr<short>(v), *x2 = x[2].ptr<short>(v);
    const short *y0 = y[0].ptr<short>(v), *y1 = y[1].ptr<short>(v), *y2 = y[2].ptr<short>(v);
    short* out_x = dx.ptr<short>(v);
    short* out_y = dy.ptr<short>(v);
    for (int u = 0; u < dx3.cols; ++u) {
      const int m0 = x0[u] * x0[u] + y0[u] * y0[u];
      const int m1 = x1[u] * x1[u] + y1[u] * y1[u];
      const int m2 = x2[u] * x2[u] + y2[u] * y2[u];
      const bool one = m1 > m0;
      const int m01 = one ? m1 : m0;
      const short bx = one ? x1[u] : x0[u], by = one ? y1[u] : y0[u];
      const bool two = m2 > m01;
      out_x[u] = two ? x2[u] : bx;
      out_y[u] = two ? y2[u] : by;
    }
  }
}

double MaxMagnitude(const cv::Mat& dx, const cv::Mat& dy) {
  int max_squared = 0;
  for (int v = 0; v < dx.rows; ++v) {
    const short* x = dx.ptr<short>(v);
    const short* y = dy.ptr<short>(v);
    for (int u = 0; u < dx.cols; ++u) max_squared = std::max(max_squared, x[u] * x[u] + y[u] * y[u]);
  }
  return std::sqrt(static_cast<double>(max_squared));
}

// The threshold t to hand cv::Canny (L2 gradient) so that it keeps exactly the
// pixels MATLAB keeps: cv::Canny keeps integer squared magnitudes m2 >
// floor(t^2), MATLAB normalised magnitudes sqrt(m2) / max > fraction. So find
// the largest m2 that MATLAB rejects and put t^2 half-way to the next integer.
double CannyThreshold(double fraction, double max_magnitude) {
  double rejected = std::floor(fraction * max_magnitude * fraction * max_magnitude);
  while (std::sqrt(rejected + 1.0) / max_magnitude <= fraction) rejected += 1.0;
  while (rejected >= 0.0 && std::sqrt(rejected) / max_magnitude > fraction) rejected -= 1.0;
  return rejected < 0.0 ? 0.0 : std::sqrt(rejected + 0.5);
}

double MagnitudeAt(const EdgeMap& map, int v, int u) {
  const double x = map.dx.at<short>(v, u), y = map.dy.at<short>(v, u);
  return std::sqrt(x * x + y * y);
}

// Vertex of the parabola through the gradient magnitude at rows v - 1, v, v + 1
// of column u, within half a pixel of v.
double SubpixelRow(const EdgeMap& map, int v, int u) {
  if (v <= 0 || v >= map.dx.rows - 1) return v;
  const double above = MagnitudeAt(map, v - 1, u), centre = MagnitudeAt(map, v, u),
               below = MagnitudeAt(map, v + 1, u);
  const double curvature = above - 2.0 * centre + below;
  if (curvature >= 0.0) return v;  // not a peak along the column (a slanted ridge)
  return v + std::clamp(0.5 * (above - below) / curvature, -0.5, 0.5);
}

// Per column the lowest edge row (integer) at or above `start_row`, -1 when none.
std::vector<int> LowestEdgePixels(const cv::Mat& edges, int start_row) {
  const int width = edges.cols;
  std::vector<int> rows(width, -1);
  int open = width;
  // All columns walk up together, row by row (memory order).
  for (int v = start_row; v >= 0 && open > 0; --v) {
    const uchar* row = edges.ptr<uchar>(v);
    for (int u = 0; u < width; ++u) {
      if (row[u] != 0 && rows[u] < 0) {
        rows[u] = v;
        --open;
      }
    }
  }
  return rows;
}

// The `low` and `high` quantiles of the L2 gradient magnitude over `rect`, in
// the maps' scaled units.
std::pair<double, double> MagnitudeQuantiles(const EdgeMap& map, const cv::Rect& rect, double low, double high) {
  std::vector<int> squared;
  squared.reserve(static_cast<size_t>(rect.area()));
  for (int v = rect.y; v < rect.y + rect.height; ++v) {
    const short* x = map.dx.ptr<short>(v);
    const short* y = map.dy.ptr<short>(v);
    for (int u = rect.x; u < rect.x + rect.width; ++u) squared.push_back(x[u] * x[u] + y[u] * y[u]);
  }
  if (squared.empty()) return {0.0, 0.0};
  const auto at = [&](double q) {
    auto nth = squared.begin() + static_cast<std::ptrdiff_t>(std::floor(q * static_cast<double>(squared.size() - 1)));
    std::nth_element(squared.begin(), nth, squared.end());
    return std::sqrt(static_cast<double>(*nth));
  };
  const double lo = at(low);
  return {lo, at(high)};
}

// The floor model's mask of the image shrunk `scale` times (255 = floor).
cv::Mat SmallFloorMask(const cv::Mat& image, const WeakEdgeOptions& o) {
  cv::Mat bgr = image;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  const int s = o.mask_scale;
  cv::Mat small;
  cv::resize(bgr, small, cv::Size(std::max(1, bgr.cols / s), std::max(1, bgr.rows / s)), 0.0, 0.0, cv::INTER_AREA);
  FloorSegmentationOptions f = o.floor;
  f.sample_width_px = std::clamp(f.sample_width_px / s, 1, small.cols);
  f.sample_height_px = std::clamp(f.sample_height_px / s, 1, small.rows);
  f.sample_bottom_margin_px = std::min(f.sample_bottom_margin_px / s, small.rows - f.sample_height_px);
  f.min_floor_component_px /= s * s;
  f.max_hole_px /= s * s;
  return SegmentFloor(small, f).floor_mask;
}

void ValidateWeakOptions(const WeakEdgeOptions& o) {
  if (!(o.low_quantile > 0.0 && o.low_quantile <= o.high_quantile && o.high_quantile < 1.0)) {
    FailOption("weak.low_quantile", "quantiles " + Str(o.low_quantile) + " and " + Str(o.high_quantile) +
                                        " must satisfy 0 < low <= high < 1");
  }
  if (o.above_px < 1 || o.above_px > 100) FailOption("weak.above_px", "value " + Str(o.above_px) + " must be in [1, 100]");
  if (o.mask_scale < 1 || o.mask_scale > 16) {
    FailOption("weak.mask_scale", "value " + Str(o.mask_scale) + " must be in [1, 16]");
  }
}

}  // namespace

EdgeMap DetectEdges(const cv::Mat& image, const EdgeDetectionOptions& options) {
  ValidateImage(image, "image");
  ValidateOptions(options);
  EdgeMap map;
  const cv::Mat smoothed = Smoothed(image, options);
  if (smoothed.channels() == 1) {
    cv::Sobel(smoothed, map.dx, CV_16S, 1, 0, kSobelAperture, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(smoothed, map.dy, CV_16S, 0, 1, kSobelAperture, 1.0, 0.0, cv::BORDER_REPLICATE);
  } else {
    cv::Mat dx3, dy3;
    cv::Sobel(smoothed, dx3, CV_16S, 1, 0, kSobelAperture, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(smoothed, dy3, CV_16S, 0, 1, kSobelAperture, 1.0, 0.0, cv::BORDER_REPLICATE);
    KeepLargestChannel(dx3, dy3, map.dx, map.dy);
  }
  const double max_scaled = MaxMagnitude(map.dx, map.dy);
  map.max_magnitude = max_scaled / kEdgeGreyScale;
  if (max_scaled <= 0.0) {  // a uniform image: MATLAB finds no edges either
    map.edges = cv::Mat::zeros(image.size(), CV_8UC1);
    return map;
  }
  map.low_abs = options.low_threshold * map.max_magnitude;
  map.high_abs = options.high_threshold * map.max_magnitude;
  cv::Canny(map.dx, map.dy, map.edges, CannyThreshold(options.low_threshold, max_scaled),
            CannyThreshold(options.high_threshold, max_scaled), true);
  return map;
}

std::vector<double> LowestEdgeRows(const EdgeMap& edges, int ignore_bottom_rows, bool subpixel) {
  if (edges.edges.empty() || edges.edges.type() != CV_8UC1) {
    throw InputError("", "edges", "expected a non-empty CV_8UC1 edge map");
  }
  ValidateCutOff(ignore_bottom_rows, edges.edges.rows, "ignore_bottom_rows");
  const std::vector<int> pixels = LowestEdgePixels(edges.edges, edges.edges.rows - 1 - ignore_bottom_rows);
  std::vector<double> rows(pixels.size(), kNaN);
  for (size_t u = 0; u < pixels.size(); ++u) {
    if (pixels[u] < 0) continue;
    rows[u] = subpixel ? SubpixelRow(edges, pixels[u], static_cast<int>(u)) : pixels[u];
  }
  return rows;
}

EdgeBoundary FindEdgeBoundary(const cv::Mat& image, const EdgeBoundaryOptions& options) {
  ValidateImage(image, "image");
  ValidateCutOff(options.ignore_bottom_rows, image.rows, "ignore_bottom_rows");
  EdgeBoundary result;
  result.edges = DetectEdges(image, options.edges);
  WeakEdgeRows contacts =
      LowestContactRows(image, result.edges, options.ignore_bottom_rows, options.weak, options.edges.subpixel);
  result.row_px = std::move(contacts.row_px);
  result.floor_mask = std::move(contacts.floor_mask);
  return result;
}

StereoEdgeMatch MatchStereoEdges(const cv::Mat& up_image, const cv::Mat& down_image, const StereoEdgeOptions& options) {
  ValidateImage(up_image, "up_image");
  ValidateImage(down_image, "down_image");
  if (up_image.size() != down_image.size()) {
    throw InputError("", "down_image",
                     "size " + std::to_string(down_image.cols) + "x" + std::to_string(down_image.rows) +
                         " differs from the up image's " + std::to_string(up_image.cols) + "x" +
                         std::to_string(up_image.rows));
  }
  if (options.min_shift_px > options.max_shift_px) {
    FailOption("min_shift_px", "min_shift_px " + std::to_string(options.min_shift_px) + " is greater than max_shift_px " +
                                   std::to_string(options.max_shift_px));
  }
  ValidateCutOff(options.up_ignore_bottom_rows, up_image.rows, "up_ignore_bottom_rows");

  StereoEdgeMatch match;
  match.up_edges = DetectEdges(up_image, options.edges);
  match.down_edges = DetectEdges(down_image, options.edges);
  const int width = up_image.cols, height = up_image.rows;
  const std::vector<int> up_rows = LowestEdgePixels(match.up_edges.edges, height - 1 - options.up_ignore_bottom_rows);
  match.row_up_px.assign(width, kNaN);
  match.row_down_px.assign(width, kNaN);
  match.shift_px.assign(width, kNaN);
  const bool subpixel = options.edges.subpixel;
  for (int u = 0; u < width; ++u) {
    const int v_up = up_rows[u];
    if (v_up < 0) continue;
    match.row_up_px[u] = subpixel ? SubpixelRow(match.up_edges, v_up, u) : v_up;
    // The paper: the first edge met going from the minimum to the maximum shift.
    const int first = std::max(0, v_up + options.min_shift_px);
    const int last = std::min(height - 1, v_up + options.max_shift_px);
    for (int v = first; v <= last; ++v) {
      if (match.down_edges.edges.at<uchar>(v, u) == 0) continue;
      match.row_down_px[u] = subpixel ? SubpixelRow(match.down_edges, v, u) : v;
      match.shift_px[u] = match.row_down_px[u] - match.row_up_px[u];
      break;
    }
  }
  return match;
}

ShiftRange StereoShiftRange(const RobotParams& params, double near_m, double far_m, double margin_px) {
  if (!std::isfinite(near_m) || !std::isfinite(far_m) || near_m <= 0.0 || near_m >= far_m) {
    FailOption("near_m", "expected 0 < near_m < far_m, got near_m " + Str(near_m) + ", far_m " + Str(far_m));
  }
  if (!std::isfinite(margin_px) || margin_px < 0.0) {
    FailOption("margin_px", "value " + Str(margin_px) + " must be a finite number >= 0");
  }
  const double fy = params.camera.fy, cy = params.camera.cy;
  const double top = -0.5, bottom = params.height - 0.5;
  double low = std::numeric_limits<double>::infinity(), high = -low;
  // Sampled densely in log distance; the shift changes smoothly with distance.
  constexpr int kSamples = 2000;
  for (int i = 0; i <= kSamples; ++i) {
    const double x = near_m * std::pow(far_m / near_m, static_cast<double>(i) / kSamples);
    const double d_down = x - params.down.forward_m, d_up = x - params.up.forward_m;
    if (d_down <= 0.0 || d_up <= 0.0) continue;
    const double row_down = FlatFloorRow(fy, cy, params.down, d_down);
    const double row_up = FlatFloorRow(fy, cy, params.up, d_up);
    if (row_down < top || row_down > bottom || row_up < top || row_up > bottom) continue;
    low = std::min(low, row_down - row_up);
    high = std::max(high, row_down - row_up);
  }
  if (low > high) {
    FailOption("near_m", "no floor point between " + Str(near_m) + " and " + Str(far_m) +
                             " m ahead is seen by both heads of robot \"" + params.robot + "\"");
  }
  return {static_cast<int>(std::floor(low - margin_px)), static_cast<int>(std::ceil(high + margin_px))};
}

WeakEdgeRows LowestContactRows(const cv::Mat& image, const EdgeMap& edges, int ignore_bottom_rows,
                               const WeakEdgeOptions& options, bool subpixel) {
  ValidateImage(image, "image");
  if (edges.edges.size() != image.size()) throw InputError("", "edges", "edge map and image differ in size");
  ValidateCutOff(ignore_bottom_rows, image.rows, "ignore_bottom_rows");
  WeakEdgeRows out;
  out.low_abs = edges.low_abs;
  out.high_abs = edges.high_abs;
  if (!options.enabled) {
    out.row_px = LowestEdgeRows(edges, ignore_bottom_rows, subpixel);
    return out;
  }
  ValidateWeakOptions(options);
  const double paper_low = edges.low_abs * kEdgeGreyScale;
  const double paper_high = edges.high_abs * kEdgeGreyScale;
  double low = paper_low, high = paper_high;
  if (edges.max_magnitude > 0.0) {
    const cv::Rect sample = FloorSampleRect(image.size(), options.floor);
    std::tie(low, high) = MagnitudeQuantiles(edges, sample, options.low_quantile, options.high_quantile);
    low = std::min(low, paper_low);
    high = std::min(std::max(high, low), paper_high);
  }
  out.low_abs = low / kEdgeGreyScale;
  out.high_abs = high / kEdgeGreyScale;
  if (edges.max_magnitude <= 0.0 || (low >= paper_low && high >= paper_high && !options.check_strong_edges)) {
    out.row_px = LowestEdgeRows(edges, ignore_bottom_rows, subpixel);  // nothing weaker to look for
    return out;
  }
  cv::Canny(edges.dx, edges.dy, out.weak_edges, low, high, true);
  out.floor_mask = SmallFloorMask(image, options);
  const int width = image.cols, s = options.mask_scale;
  const cv::Mat& mask = out.floor_mask;
  std::vector<int> rows(width, -1);
  int open = width;
  for (int v = image.rows - 1 - ignore_bottom_rows; v >= 0 && open > 0; --v) {
    const uchar* weak = out.weak_edges.ptr<uchar>(v);
    const uchar* strong = edges.edges.ptr<uchar>(v);
    // Floor at either of two heights above the edge: a grout line or a seam
    // a few pixels wide has floor right above it.
    const int near = v - options.above_px, far = v - 2 * options.above_px;
    const uchar* near_row = near >= 0 ? mask.ptr<uchar>(std::min(mask.rows - 1, near / s)) : nullptr;
    const uchar* far_row = far >= 0 ? mask.ptr<uchar>(std::min(mask.rows - 1, far / s)) : nullptr;
    for (int u = 0; u < width; ++u) {
      if (rows[u] >= 0 || (weak[u] == 0 && strong[u] == 0)) continue;
      const int m = std::min(mask.cols - 1, u / s);
      const bool floor_above = (near_row && near_row[m] != 0) || (far_row && far_row[m] != 0);
      if (floor_above && (strong[u] == 0 || options.check_strong_edges)) continue;  // a mark on the floor
      rows[u] = v;
      --open;
    }
  }
  out.row_px.assign(width, kNaN);
  for (int u = 0; u < width; ++u) {
    if (rows[u] >= 0) out.row_px[u] = subpixel ? SubpixelRow(edges, rows[u], u) : rows[u];
  }
  return out;
}

}  // namespace rovio
