#include "core/edge_boundary.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include "core/camera_model.h"
#include "core/error.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

// Scratch images of one thread, reused from call to call: fresh image-sized
// buffers cost more in page faults than the filters that fill them.
struct Scratch {
  cv::Mat planes[3];    // CV_8U: the image's channels, or its grey
  cv::Mat smoothed[3];  // CV_16S: each of them smoothed, times kEdgeGreyScale
};

Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

// The Gaussian's kernel as cv::GaussianBlur builds it for a CV_16S image,
// times `scale`.
cv::Mat GaussianKernel(int size, double sigma, double scale) {
  cv::Mat kernel = cv::getGaussianKernel(size, sigma, CV_32F);
  if (scale != 1.0) kernel *= scale;
  return kernel;
}

// A grey level plane smoothed by one Gaussian (size 1: none) and scaled by
// kEdgeGreyScale into CV_16S. The scale is folded into the kernel: multiplying
// by a power of two is exact in float, so this gives the same shorts as
// cv::GaussianBlur of the plane converted to CV_16S first, without reading and
// writing that 16-bit copy.
void SmoothPlane(const cv::Mat& plane, int size, double sigma, cv::Mat& out) {
  if (size <= 1) {
    plane.convertTo(out, CV_16S, kEdgeGreyScale);
    return;
  }
  cv::sepFilter2D(plane, out, CV_16S, GaussianKernel(size, sigma, kEdgeGreyScale), GaussianKernel(size, sigma, 1.0),
                  cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
}

// The grey image, or each channel for kLargestChannel, smoothed and scaled by
// kEdgeGreyScale into CV_16S (in `scratch.smoothed`); returns how many planes.
int SmoothedPlanes(const cv::Mat& image, const EdgeDetectionOptions& o, Scratch& scratch) {
  if (image.channels() == 3 && o.channels == EdgeChannels::kLargestChannel) {
    // Three channels at the grey path's precision (blurring in 8 bits is
    // faster, but its rounding turns carpet tufts into edges), and the two
    // Gaussians as one: their variances add (sigma 2.0 for the defaults), with
    // a kernel of +-3 sigma (13 taps instead of 7 + 13; a third less time).
    const double paper_sigma =
        o.blur_size_px <= 1 ? 0.0
                            : (o.blur_sigma_px > 0.0 ? o.blur_sigma_px : 0.3 * ((o.blur_size_px - 1) * 0.5 - 1.0) + 0.8);
    const double sigma = std::sqrt(paper_sigma * paper_sigma + o.matlab_sigma_px * o.matlab_sigma_px);
    const int kernel = sigma > 0.0 ? 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1 : 1;
    cv::split(image, scratch.planes);
    for (int c = 0; c < 3; ++c) SmoothPlane(scratch.planes[c], kernel, sigma, scratch.smoothed[c]);
    return 3;
  }
  if (image.channels() == 3) {
    cv::cvtColor(image, scratch.planes[0], cv::COLOR_BGR2GRAY);
  } else {
    scratch.planes[0] = image;
  }
  // Grey before blur: both are linear, so the order only changes rounding, and
  // blurring one channel is a third of the work.
  cv::Mat& smoothed = scratch.smoothed[0];
  SmoothPlane(scratch.planes[0], o.blur_size_px, o.blur_sigma_px, smoothed);
  if (o.matlab_sigma_px > 0.0) {
    cv::GaussianBlur(smoothed, smoothed, cv::Size(0, 0), o.matlab_sigma_px, o.matlab_sigma_px, cv::BORDER_REPLICATE);
  }
  if (image.channels() == 1) scratch.planes[0] = cv::Mat();  // not the caller's image
  return 1;
}

// One row of the 3 x 3 Sobel derivatives of a CV_16S plane and their squared
// magnitude, from its rows v - 1, v and v + 1 (the caller replicates the border
// rows; here the border columns). In integers, so exactly what cv::Sobel's
// float filters give; the derivatives fit int16 (see LargestChannelSobel), so
// the compiler vectorises the loop in 16-bit lanes.
struct GradientRow {
  explicit GradientRow(int width) : dx(width), dy(width), squared(width) {}
  std::vector<short> dx, dy;
  std::vector<int> squared;
};

void SobelRow(const short* above, const short* centre, const short* below, GradientRow& out) {
  const int width = static_cast<int>(out.dx.size());
  short* dx = out.dx.data();
  short* dy = out.dy.data();
  int* squared = out.squared.data();
  const auto at = [&](int u, int left, int right) {
    const short x = static_cast<short>((above[right] - above[left]) + 2 * (centre[right] - centre[left]) +
                                       (below[right] - below[left]));
    const short y = static_cast<short>((below[left] + 2 * below[u] + below[right]) -
                                       (above[left] + 2 * above[u] + above[right]));
    dx[u] = x;
    dy[u] = y;
    squared[u] = x * x + y * y;
  };
  at(0, 0, std::min(1, width - 1));
  for (int u = 1; u < width - 1; ++u) at(u, u - 1, u + 1);
  if (width > 1) at(width - 1, width - 2, width - 1);
}

// Per pixel keeps the candidate's derivatives where its squared magnitude is
// larger than the best so far (ties keep the earlier plane).
void KeepLarger(const GradientRow& candidate, GradientRow& best) {
  const int width = static_cast<int>(best.dx.size());
  const short *dx = candidate.dx.data(), *dy = candidate.dy.data();
  const int* squared = candidate.squared.data();
  short *best_dx = best.dx.data(), *best_dy = best.dy.data();
  int* best_squared = best.squared.data();
  for (int u = 0; u < width; ++u) {
    // All loaded first, then selected: so the compiler vectorises the loop.
    const short x = dx[u], y = dy[u], bx = best_dx[u], by = best_dy[u];
    const int m = squared[u], bm = best_squared[u];
    const bool larger = m > bm;
    best_dx[u] = larger ? x : bx;
    best_dy[u] = larger ? y : by;
    best_squared[u] = larger ? m : bm;
  }
}

// Sobel derivatives (aperture 3, border replicated) of the plane with the
// largest gradient per pixel (the common simplification of Di Zenzo's
// multi-channel gradient; one plane: just its derivatives), and the largest
// squared magnitude. Sobel 3 x 3 of a kEdgeGreyScale x 255 step is at most
// 4 * 4080 = 16320, well inside int16.
int LargestChannelSobel(const cv::Mat* planes, int count, cv::Mat& dx, cv::Mat& dy) {
  const int width = planes[0].cols, height = planes[0].rows;
  dx.create(planes[0].size(), CV_16SC1);
  dy.create(planes[0].size(), CV_16SC1);
  GradientRow best(width), candidate(width);
  int max_squared = 0;
  for (int v = 0; v < height; ++v) {
    const int up = std::max(v - 1, 0), down = std::min(v + 1, height - 1);
    for (int c = 0; c < count; ++c) {
      const cv::Mat& p = planes[c];
      SobelRow(p.ptr<short>(up), p.ptr<short>(v), p.ptr<short>(down), c == 0 ? best : candidate);
      if (c > 0) KeepLarger(candidate, best);
    }
    std::copy(best.dx.begin(), best.dx.end(), dx.ptr<short>(v));
    std::copy(best.dy.begin(), best.dy.end(), dy.ptr<short>(v));
    for (int m : best.squared) max_squared = std::max(max_squared, m);
  }
  return max_squared;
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
  const auto rank = [&](double q) {
    return static_cast<std::ptrdiff_t>(std::floor(q * static_cast<double>(squared.size() - 1)));
  };
  const auto lo = squared.begin() + rank(low), hi = squared.begin() + rank(high);
  std::nth_element(squared.begin(), lo, squared.end());
  const int low_value = *lo;
  std::nth_element(lo, hi, squared.end());  // the ranks from lo on are all behind lo now
  return {std::sqrt(static_cast<double>(low_value)), std::sqrt(static_cast<double>(*hi))};
}

// cv::resize's INTER_AREA shrink of an 8-bit image by s = 4, 8 or 16 (its
// sides multiples of s): per block the mean of its s x s pixels, rounded half
// to even, as OpenCV's saturate_cast of sum * (1.f / (s * s)) (exact for a
// power of two; OpenCV's vectorised s = 2 rounds halves up). The same bytes,
// but OpenCV vectorises only s = 2 and this plain loop is several times faster.
void ShrinkByBlockMeans(const cv::Mat& image, int s, cv::Mat& small) {
  const int channels = image.channels(), width = image.cols * channels, area = s * s;
  const int shift = s == 4 ? 4 : (s == 8 ? 6 : 8);  // log2(area): shifts, not divisions
  small.create(image.rows / s, image.cols / s, image.type());
  std::vector<int> sums(width);
  for (int v = 0; v < small.rows; ++v) {
    std::fill(sums.begin(), sums.end(), 0);
    for (int k = 0; k < s; ++k) {
      const uchar* row = image.ptr<uchar>(v * s + k);
      for (int i = 0; i < width; ++i) sums[i] += row[i];
    }
    uchar* out = small.ptr<uchar>(v);
    for (int u = 0; u < small.cols; ++u) {
      for (int c = 0; c < channels; ++c) {
        int sum = 0;
        for (int k = 0; k < s; ++k) sum += sums[(u * s + k) * channels + c];
        const int mean = sum >> shift, rest = sum & (area - 1);
        out[u * channels + c] = static_cast<uchar>(mean + (2 * rest > area || (2 * rest == area && mean % 2 == 1)));
      }
    }
  }
}

// The floor model's mask of the image shrunk `scale` times (255 = floor).
cv::Mat SmallFloorMask(const cv::Mat& image, const WeakEdgeOptions& o) {
  cv::Mat bgr = image;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  const int s = o.mask_scale;
  thread_local cv::Mat small;
  if ((s == 4 || s == 8 || s == 16) && bgr.cols % s == 0 && bgr.rows % s == 0) {
    ShrinkByBlockMeans(bgr, s, small);
  } else {
    cv::resize(bgr, small, cv::Size(std::max(1, bgr.cols / s), std::max(1, bgr.rows / s)), 0.0, 0.0,
               cv::INTER_AREA);
  }
  FloorSegmentationOptions f = o.floor;
  f.sample_width_px = std::clamp(f.sample_width_px / s, 1, small.cols);
  f.sample_height_px = std::clamp(f.sample_height_px / s, 1, small.rows);
  f.sample_bottom_margin_px = std::min(f.sample_bottom_margin_px / s, small.rows - f.sample_height_px);
  f.min_floor_component_px /= s * s;
  f.max_hole_px /= s * s;
  return SegmentFloor(small, f).floor_mask;
}

// The paper's edges from the weak search's (whose thresholds are not above
// the paper's, so that its edges include the paper's): Canny's hysteresis
// again, on the weak edge pixels only (non-maximum suppression does not depend
// on the thresholds): those whose squared magnitude is above `low_squared`,
// 8-connected to one above `high_squared`. The same map as cv::Canny's with
// the paper's thresholds, at a fraction of its cost.
cv::Mat PaperEdgesWithin(const cv::Mat& weak, const EdgeMap& map, int low_squared, int high_squared) {
  const int width = weak.cols, height = weak.rows;
  cv::Mat edges = cv::Mat::zeros(weak.size(), CV_8UC1);
  const auto squared = [&](int v, int u) {
    const int x = map.dx.at<short>(v, u), y = map.dy.at<short>(v, u);
    return x * x + y * y;
  };
  std::vector<cv::Point> stack;
  const auto grow = [&](int v, int u) {
    edges.at<uchar>(v, u) = 255;
    stack.push_back({u, v});
    while (!stack.empty()) {
      const cv::Point p = stack.back();
      stack.pop_back();
      for (int nv = std::max(p.y - 1, 0); nv <= std::min(p.y + 1, height - 1); ++nv) {
        const uchar* weak_row = weak.ptr<uchar>(nv);
        uchar* edge_row = edges.ptr<uchar>(nv);
        for (int nu = std::max(p.x - 1, 0); nu <= std::min(p.x + 1, width - 1); ++nu) {
          if (weak_row[nu] == 0 || edge_row[nu] != 0 || squared(nv, nu) <= low_squared) continue;
          edge_row[nu] = 255;
          stack.push_back({nu, nv});
        }
      }
    }
  };
  for (int v = 0; v < height; ++v) {
    const uchar* weak_row = weak.ptr<uchar>(v);
    const uchar* edge_row = edges.ptr<uchar>(v);
    // Weak edges are sparse: memchr jumps to the next one (cv::Canny marks them 255).
    for (const uchar* p = weak_row; (p = static_cast<const uchar*>(std::memchr(p, 255, weak_row + width - p)));
         ++p) {
      const int u = static_cast<int>(p - weak_row);
      if (edge_row[u] == 0 && squared(v, u) > high_squared) grow(v, u);
    }
  }
  return edges;
}

// The integer threshold cv::Canny (L2 gradient) compares squared magnitudes with.
int CannySquaredThreshold(double threshold) {
  const double t = std::min(32767.0, threshold);
  return cvFloor(t > 0.0 ? t * t : t);
}

// DetectEdges without the edges: the derivatives, the largest magnitude and
// the paper's thresholds (edges stays empty).
EdgeMap EdgeGradients(const cv::Mat& image, const EdgeDetectionOptions& options) {
  ValidateImage(image, "image");
  ValidateOptions(options);
  EdgeMap map;
  Scratch& scratch = ThreadScratch();
  const int planes = SmoothedPlanes(image, options, scratch);
  map.max_magnitude = std::sqrt(static_cast<double>(LargestChannelSobel(scratch.smoothed, planes, map.dx, map.dy))) /
                      kEdgeGreyScale;
  map.low_abs = options.low_threshold * map.max_magnitude;
  map.high_abs = options.high_threshold * map.max_magnitude;
  return map;
}

// The paper's thresholds for cv::Canny, in the maps' scaled units.
std::pair<double, double> PaperCannyThresholds(const EdgeMap& map, const EdgeDetectionOptions& options) {
  const double max_scaled = map.max_magnitude * kEdgeGreyScale;
  return {CannyThreshold(options.low_threshold, max_scaled), CannyThreshold(options.high_threshold, max_scaled)};
}

// The paper's edge map of `map` (its gradients).
cv::Mat PaperEdges(const EdgeMap& map, const EdgeDetectionOptions& options) {
  if (map.max_magnitude <= 0.0) return cv::Mat::zeros(map.dx.size(), CV_8UC1);  // uniform: MATLAB finds none either
  const auto [low, high] = PaperCannyThresholds(map, options);
  cv::Mat edges;
  cv::Canny(map.dx, map.dy, edges, low, high, true);
  return edges;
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
  EdgeMap map = EdgeGradients(image, options);
  map.edges = PaperEdges(map, options);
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

namespace {

// Whether neither map has an edge in the eight columns at `weak` and `strong`.
bool NoEdgeIn8(const uchar* weak, const uchar* strong) {
  std::uint64_t a, b;
  std::memcpy(&a, weak, sizeof a);
  std::memcpy(&b, strong, sizeof b);
  return (a | b) == 0;
}

// LowestContactRows' work. With `paper` (FindEdgeBoundary) `edges` has no edge
// map yet and gets the paper's: from the weak search's edges when that runs
// (PaperEdgesWithin, a fraction of a second Canny's cost), else by cv::Canny.
WeakEdgeRows ContactRows(const cv::Mat& image, EdgeMap& edges, int ignore_bottom_rows, const WeakEdgeOptions& options,
                         bool subpixel, const EdgeDetectionOptions* paper) {
  const auto add_paper_edges = [&] {
    if (paper != nullptr) edges.edges = PaperEdges(edges, *paper);
  };
  WeakEdgeRows out;
  out.low_abs = edges.low_abs;
  out.high_abs = edges.high_abs;
  if (!options.enabled) {
    add_paper_edges();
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
    add_paper_edges();
    out.row_px = LowestEdgeRows(edges, ignore_bottom_rows, subpixel);  // nothing weaker to look for
    return out;
  }
  cv::Canny(edges.dx, edges.dy, out.weak_edges, low, high, true);
  if (paper != nullptr) {
    const auto [paper_low_t, paper_high_t] = PaperCannyThresholds(edges, *paper);
    const int low_squared = CannySquaredThreshold(paper_low_t), high_squared = CannySquaredThreshold(paper_high_t);
    if (CannySquaredThreshold(low) <= low_squared && CannySquaredThreshold(high) <= high_squared) {
      edges.edges = PaperEdgesWithin(out.weak_edges, edges, low_squared, high_squared);
    } else {
      add_paper_edges();  // a threshold equal to the paper's squared to a larger integer: never seen, but exact
    }
  }
  out.floor_mask = SmallFloorMask(image, options);
  const int width = image.cols, s = options.mask_scale;
  const cv::Mat& mask = out.floor_mask;
  const std::vector<int> upright_bottoms =
      ThinUprightBottoms(FindThinUprights(out.weak_edges, edges.dx, edges.dy, mask, s, options.uprights), width);
  const int tolerance = options.uprights.bottom_tolerance_px;
  // An edge at an upright's foot: at most `tolerance` rows above where its
  // sides end, or a little further below (the sides' gradient turns at the corner).
  const auto at_upright_foot = [&](int u, int v) {
    return upright_bottoms[u] >= 0 && v >= upright_bottoms[u] - tolerance && v <= upright_bottoms[u] + 2 * tolerance;
  };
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
      if (weak[u] == 0 && strong[u] == 0) {
        // Edge pixels are sparse: skip eight edge-free columns at a time.
        while (u + 8 < width && NoEdgeIn8(weak + u + 1, strong + u + 1)) u += 8;
        continue;
      }
      if (rows[u] >= 0) continue;
      const int m = std::min(mask.cols - 1, u / s);
      const bool floor_above = (near_row && near_row[m] != 0) || (far_row && far_row[m] != 0);
      if (floor_above && (strong[u] == 0 || options.check_strong_edges) && !at_upright_foot(u, v)) {
        continue;  // a mark on the floor
      }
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

}  // namespace

WeakEdgeRows LowestContactRows(const cv::Mat& image, const EdgeMap& edges, int ignore_bottom_rows,
                               const WeakEdgeOptions& options, bool subpixel) {
  ValidateImage(image, "image");
  if (edges.edges.size() != image.size()) throw InputError("", "edges", "edge map and image differ in size");
  ValidateCutOff(ignore_bottom_rows, image.rows, "ignore_bottom_rows");
  EdgeMap map = edges;  // shares the images; ContactRows leaves them as they are without `paper`
  return ContactRows(image, map, ignore_bottom_rows, options, subpixel, nullptr);
}

EdgeBoundary FindEdgeBoundary(const cv::Mat& image, const EdgeBoundaryOptions& options) {
  ValidateImage(image, "image");
  ValidateCutOff(options.ignore_bottom_rows, image.rows, "ignore_bottom_rows");
  EdgeBoundary result;
  result.edges = EdgeGradients(image, options.edges);
  WeakEdgeRows contacts = ContactRows(image, result.edges, options.ignore_bottom_rows, options.weak,
                                      options.edges.subpixel, &options.edges);
  result.row_px = std::move(contacts.row_px);
  result.floor_mask = std::move(contacts.floor_mask);
  result.weak_edges = std::move(contacts.weak_edges);
  return result;
}

}  // namespace rovio
