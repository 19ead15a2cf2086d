#include "core/floor_segmentation.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "core/error.h"

namespace rovio {
namespace {

constexpr const char* kField = "floor_segmentation";

[[noreturn]] void FailOption(const std::string& option, const std::string& problem) {
  throw InputError("", std::string(kField) + "." + option, problem);
}

std::string Str(double value) {
  std::string s = std::to_string(value);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

void RequireAtLeast(const std::string& option, double value, double min) {
  if (!std::isfinite(value) || value < min) {
    FailOption(option, "value " + Str(value) + " must be a finite number >= " + Str(min));
  }
}

void ValidateOptions(const FloorSegmentationOptions& o) {
  RequireAtLeast("sample_width_px", o.sample_width_px, 1);
  RequireAtLeast("sample_height_px", o.sample_height_px, 1);
  RequireAtLeast("sample_bottom_margin_px", o.sample_bottom_margin_px, 0);
  if (!std::isfinite(o.trim_percent) || o.trim_percent < 0.0 || o.trim_percent >= 50.0) {
    FailOption("trim_percent", "value " + Str(o.trim_percent) + " must be in [0, 50)");
  }
  RequireAtLeast("tolerance", o.tolerance, 0.0);
  if (!std::isfinite(o.max_shadow) || o.max_shadow < 0.0 || o.max_shadow > 0.9) {
    FailOption("max_shadow", "value " + Str(o.max_shadow) + " must be in [0, 0.9]");
  }
  if (!std::isfinite(o.max_mahalanobis) || o.max_mahalanobis <= 0.0) {
    FailOption("max_mahalanobis", "value " + Str(o.max_mahalanobis) + " must be a finite number > 0");
  }
  if (o.morphology_size_px < 1 || o.morphology_size_px % 2 == 0) {
    FailOption("morphology_size_px", "value " + std::to_string(o.morphology_size_px) + " must be odd and >= 1");
  }
  RequireAtLeast("max_hole_px", o.max_hole_px, 0);
  RequireAtLeast("min_floor_component_px", o.min_floor_component_px, 0);
}

void ValidateImage(const cv::Mat& bgr) {
  if (bgr.empty()) throw InputError("", "image", "empty image");
  if (bgr.type() != CV_8UC3) {
    throw InputError("", "image", "expected an 8-bit 3-channel BGR image (CV_8UC3), got type " +
                                      std::to_string(bgr.type()) + " with " + std::to_string(bgr.channels()) +
                                      " channel(s)");
  }
}

// How a shadow moves a colour: channels marked in `scaled` shrink towards
// `black` by the shadow's factor (BGR: all towards 0; Lab: towards L* = -16 and
// a* = b* = 0, which keeps the chromaticity; HSV: only V).
struct ShadowModel {
  cv::Vec3d black;
  cv::Vec3d scaled;
};

ShadowModel ShadowOf(FloorColorSpace space) {
  switch (space) {
    case FloorColorSpace::kLab: return {{-16.0 * 255.0 / 100.0, 128.0, 128.0}, {1.0, 1.0, 1.0}};
    case FloorColorSpace::kHsv: return {{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}};
    case FloorColorSpace::kBgr: break;
  }
  return {{0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}};
}

// Value at the given rank (0-based) of a 256-bin histogram.
int HistogramRank(const std::array<int, 256>& histogram, int rank) {
  int seen = 0;
  for (int value = 0; value < 256; ++value) {
    seen += histogram[value];
    if (seen > rank) return value;
  }
  return 255;
}

void FitRange(const cv::Mat& sample, const FloorSegmentationOptions& o, FloorColorStats& stats) {
  std::array<std::array<int, 256>, 3> histograms{};
  for (int v = 0; v < sample.rows; ++v) {
    const cv::Vec3b* row = sample.ptr<cv::Vec3b>(v);
    for (int u = 0; u < sample.cols; ++u) {
      for (int c = 0; c < 3; ++c) ++histograms[c][row[u][c]];
    }
  }
  const bool percentile = o.model == FloorColorModel::kPercentile;  // kMinMax: the bare range
  const int n = sample.rows * sample.cols;
  const int low_rank = percentile ? static_cast<int>(std::floor(o.trim_percent / 100.0 * (n - 1))) : 0;
  const double widen = percentile ? o.tolerance : 0.0;
  const double keep = 1.0 - (percentile ? o.max_shadow : 0.0);  // darkest shadow factor
  const ShadowModel shadow = ShadowOf(o.color_space);
  for (int c = 0; c < 3; ++c) {
    double low = HistogramRank(histograms[c], low_rank) - widen;
    double high = HistogramRank(histograms[c], n - 1 - low_rank) + widen;
    if (shadow.scaled[c] != 0.0) {  // the bounding box of the darkened range
      low = std::min(low, shadow.black[c] + keep * (low - shadow.black[c]));
      high = std::max(high, shadow.black[c] + keep * (high - shadow.black[c]));
    }
    stats.low[c] = std::max(0.0, std::floor(low));
    stats.high[c] = std::min(255.0, std::ceil(high));
  }
}

void FitGaussian(const cv::Mat& sample, FloorColorStats& stats) {
  // Sums of x and x x' in integers (exact), then mean and covariance (1 / n).
  int64_t sum[3] = {0, 0, 0}, products[3][3] = {};
  for (int v = 0; v < sample.rows; ++v) {
    const cv::Vec3b* row = sample.ptr<cv::Vec3b>(v);
    for (int u = 0; u < sample.cols; ++u) {
      for (int i = 0; i < 3; ++i) {
        sum[i] += row[u][i];
        for (int j = i; j < 3; ++j) products[i][j] += row[u][i] * row[u][j];
      }
    }
  }
  const double n = static_cast<double>(sample.rows) * sample.cols;
  cv::Matx33d covariance;
  for (int i = 0; i < 3; ++i) stats.mean[i] = sum[i] / n;
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      covariance(i, j) = covariance(j, i) = products[i][j] / n - stats.mean[i] * stats.mean[j];
    }
  }
  // One 8-bit unit squared on the diagonal keeps a uniform sample invertible
  // (it is about the quantisation and sensor noise floor anyway).
  covariance += cv::Matx33d::eye();
  stats.inverse_covariance = covariance.inv(cv::DECOMP_CHOLESKY);
}

cv::Mat ClassifyByMahalanobis(const cv::Mat& converted, const FloorColorStats& stats,
                              const FloorSegmentationOptions& o) {
  const cv::Matx33d& a = stats.inverse_covariance;  // symmetric
  const float a00 = static_cast<float>(a(0, 0)), a11 = static_cast<float>(a(1, 1)), a22 = static_cast<float>(a(2, 2));
  const float a01 = static_cast<float>(a(0, 1)), a02 = static_cast<float>(a(0, 2)), a12 = static_cast<float>(a(1, 2));
  const float m0 = static_cast<float>(stats.mean[0]), m1 = static_cast<float>(stats.mean[1]),
              m2 = static_cast<float>(stats.mean[2]);
  // A pixel x may be a floor colour darkened by a factor f >= 1 - max_shadow:
  // brighten it by t = 1 / f - 1 along d = (x - black) * scaled and take the t
  // in [0, max_brighten] nearest to the mean. With r = x - mean the squared
  // distance is r'Ar + 2 t d'Ar + t^2 d'Ad, a 1-D quadratic in t; and
  // d = scaled * (r + c) with c = mean - black.
  const ShadowModel shadow = ShadowOf(o.color_space);
  const float s0 = static_cast<float>(shadow.scaled[0]), s1 = static_cast<float>(shadow.scaled[1]),
              s2 = static_cast<float>(shadow.scaled[2]);
  const float c0 = static_cast<float>(stats.mean[0] - shadow.black[0]),
              c1 = static_cast<float>(stats.mean[1] - shadow.black[1]),
              c2 = static_cast<float>(stats.mean[2] - shadow.black[2]);
  const float max_brighten = static_cast<float>(1.0 / (1.0 - o.max_shadow) - 1.0);
  const float max_d2 = static_cast<float>(o.max_mahalanobis * o.max_mahalanobis);

  // Planar channels and a branch-free body let the compiler vectorise the loop.
  cv::Mat planes[3];
  cv::split(converted, planes);
  cv::Mat mask(converted.size(), CV_8UC1);
  const int width = converted.cols;
  for (int v = 0; v < converted.rows; ++v) {
    const uchar* in0 = planes[0].ptr<uchar>(v);
    const uchar* in1 = planes[1].ptr<uchar>(v);
    const uchar* in2 = planes[2].ptr<uchar>(v);
    uchar* out = mask.ptr<uchar>(v);
    for (int u = 0; u < width; ++u) {
      const float r0 = in0[u] - m0, r1 = in1[u] - m1, r2 = in2[u] - m2;
      const float ar0 = a00 * r0 + a01 * r1 + a02 * r2;
      const float ar1 = a01 * r0 + a11 * r1 + a12 * r2;
      const float ar2 = a02 * r0 + a12 * r1 + a22 * r2;
      const float rar = r0 * ar0 + r1 * ar1 + r2 * ar2;
      const float d0 = s0 * (r0 + c0), d1 = s1 * (r1 + c1), d2 = s2 * (r2 + c2);
      const float dar = d0 * ar0 + d1 * ar1 + d2 * ar2;
      const float dad = d0 * (a00 * d0 + a01 * d1 + a02 * d2) + d1 * (a01 * d0 + a11 * d1 + a12 * d2) +
                        d2 * (a02 * d0 + a12 * d1 + a22 * d2);
      const float safe_dad = dad > 1e-20f ? dad : 1e-20f;  // d = 0: black itself
      float t = -dar / safe_dad;
      t = t < 0.0f ? 0.0f : t;
      t = t > max_brighten ? max_brighten : t;
      const float best = rar + t * (2.0f * dar + t * dad);
      out[u] = best <= max_d2 ? 255 : 0;
    }
  }
  return mask;
}

template <typename Remove>
void RelabelComponents(cv::Mat& mask, const cv::Mat& source, uchar new_value, Remove remove) {
  // connectedComponents and our own area count: OpenCV's WithStats variant
  // costs several times more here.
  cv::Mat labels;
  const int count = cv::connectedComponents(source, labels, 8, CV_32S);
  std::vector<int> area(count, 0);
  for (int v = 0; v < labels.rows; ++v) {
    const int* l = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) ++area[l[u]];
  }
  std::vector<uchar> change(count, 0);
  bool any = false;
  for (int label = 1; label < count; ++label) {
    change[label] = remove(area[label]) ? 1 : 0;
    any = any || change[label];
  }
  if (!any) return;
  for (int v = 0; v < mask.rows; ++v) {
    const int* l = labels.ptr<int>(v);
    uchar* m = mask.ptr<uchar>(v);
    for (int u = 0; u < mask.cols; ++u) {
      if (change[l[u]]) m[u] = new_value;
    }
  }
}

}  // namespace

FloorSegmentationOptions PaperFloorSegmentation() { return FloorSegmentationOptions{}; }

FloorSegmentationOptions RobustFloorSegmentation() {
  FloorSegmentationOptions o;
  o.color_space = FloorColorSpace::kLab;
  o.model = FloorColorModel::kGaussian;
  o.max_mahalanobis = 3.5;
  o.max_shadow = 0.15;
  o.morphology = FloorMorphology::kClose;
  o.morphology_size_px = 3;
  o.max_hole_px = 0;
  o.min_floor_component_px = 80;
  return o;
}

cv::Rect FloorSampleRect(const cv::Size& image_size, const FloorSegmentationOptions& o) {
  ValidateOptions(o);
  if (o.sample_width_px > image_size.width) {
    FailOption("sample_width_px", "sample rectangle " + std::to_string(o.sample_width_px) +
                                      " px wide does not fit in the image (" + std::to_string(image_size.width) +
                                      " px wide)");
  }
  if (o.sample_height_px + o.sample_bottom_margin_px > image_size.height) {
    FailOption("sample_height_px", "sample rectangle " + std::to_string(o.sample_height_px) + " px high at " +
                                       std::to_string(o.sample_bottom_margin_px) +
                                       " px from the bottom does not fit in the image (" +
                                       std::to_string(image_size.height) + " px high)");
  }
  return {(image_size.width - o.sample_width_px) / 2,
          image_size.height - o.sample_bottom_margin_px - o.sample_height_px, o.sample_width_px,
          o.sample_height_px};
}

cv::Mat ConvertFloorColorSpace(const cv::Mat& bgr, FloorColorSpace space) {
  ValidateImage(bgr);
  cv::Mat out;
  switch (space) {
    case FloorColorSpace::kBgr: return bgr;
    case FloorColorSpace::kHsv: cv::cvtColor(bgr, out, cv::COLOR_BGR2HSV); return out;
    case FloorColorSpace::kLab: cv::cvtColor(bgr, out, cv::COLOR_BGR2Lab); return out;
  }
  return bgr;
}

FloorColorStats FitFloorColors(const cv::Mat& converted, const cv::Rect& sample,
                               const FloorSegmentationOptions& o) {
  ValidateImage(converted);
  if ((sample & cv::Rect(0, 0, converted.cols, converted.rows)) != sample || sample.empty()) {
    FailOption("sample", "sample rectangle is empty or outside the image");
  }
  FloorColorStats stats;
  const cv::Mat patch = converted(sample);
  if (o.model == FloorColorModel::kGaussian) {
    FitGaussian(patch, stats);
  } else {
    FitRange(patch, o, stats);
  }
  return stats;
}

cv::Mat ClassifyFloorPixels(const cv::Mat& converted, const FloorColorStats& stats,
                            const FloorSegmentationOptions& o) {
  ValidateImage(converted);
  if (o.model == FloorColorModel::kGaussian) return ClassifyByMahalanobis(converted, stats, o);
  cv::Mat mask;
  cv::inRange(converted, stats.low, stats.high, mask);
  return mask;
}

void CleanFloorMask(cv::Mat& mask, const FloorSegmentationOptions& o) {
  if (o.morphology != FloorMorphology::kNone && o.morphology_size_px > 1) {
    const cv::Mat kernel =
        cv::getStructuringElement(cv::MORPH_RECT, cv::Size(o.morphology_size_px, o.morphology_size_px));
    if (o.morphology == FloorMorphology::kDilate) {
      cv::dilate(mask, mask, kernel);
    } else {
      cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
    }
  }
  if (o.max_hole_px > 0) {
    cv::Mat holes;
    cv::bitwise_not(mask, holes);
    RelabelComponents(mask, holes, 255, [&](int area) { return area <= o.max_hole_px; });
  }
  if (o.min_floor_component_px > 1) {
    RelabelComponents(mask, mask.clone(), 0, [&](int area) { return area < o.min_floor_component_px; });
  }
}

std::vector<double> FloorBoundaryRows(const cv::Mat& mask, double row_offset_px) {
  if (mask.empty() || mask.type() != CV_8UC1) throw InputError("", "floor_mask", "expected a non-empty CV_8UC1 mask");
  const int width = mask.cols;
  std::vector<double> rows(width, std::numeric_limits<double>::quiet_NaN());
  // Walk all columns up together, row by row (row-major memory order).
  std::vector<uchar> walking(width);
  const uchar* bottom = mask.ptr<uchar>(mask.rows - 1);
  int open = 0;
  for (int u = 0; u < width; ++u) {
    walking[u] = bottom[u] != 0;
    open += walking[u];
  }
  for (int v = mask.rows - 2; v >= 0 && open > 0; --v) {
    const uchar* row = mask.ptr<uchar>(v);
    for (int u = 0; u < width; ++u) {
      if (walking[u] && row[u] == 0) {
        rows[u] = v + 0.5 + row_offset_px;
        walking[u] = 0;
        --open;
      }
    }
  }
  return rows;
}

FloorBoundary SegmentFloor(const cv::Mat& bgr, const FloorSegmentationOptions& options) {
  ValidateImage(bgr);
  FloorBoundary result;
  result.sample = FloorSampleRect(bgr.size(), options);
  const cv::Mat converted = ConvertFloorColorSpace(bgr, options.color_space);
  result.stats = FitFloorColors(converted, result.sample, options);
  result.floor_mask = ClassifyFloorPixels(converted, result.stats, options);
  CleanFloorMask(result.floor_mask, options);
  const bool dilated = options.morphology == FloorMorphology::kDilate;
  const double offset = dilated && options.compensate_dilation ? options.morphology_size_px / 2 : 0.0;
  result.row_px = FloorBoundaryRows(result.floor_mask, offset);
  return result;
}

}  // namespace rovio
