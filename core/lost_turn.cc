#include "core/lost_turn.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace rovio {
namespace {

void ValidateOptions(const LostTurnOptions& o) {
  if (!(o.min_correlation > 0.0 && o.min_correlation <= 1.0)) {
    throw InputError("", "lost_turn.min_correlation", "value " + std::to_string(o.min_correlation) + " must be in (0, 1]");
  }
  if (o.small_width_px < 16 || o.small_width_px > 4096) {
    throw InputError("", "lost_turn.small_width_px", "value " + std::to_string(o.small_width_px) + " must be in [16, 4096]");
  }
  if (!(o.texture_sigma_px > 0.0 && o.texture_sigma_px <= 50.0)) {
    throw InputError("", "lost_turn.texture_sigma_px",
                     "value " + std::to_string(o.texture_sigma_px) + " must be in (0, 50]");
  }
}

void ValidateImage(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw InputError("", "image", "expected a non-empty 8-bit grey or BGR image");
  }
}

// The image's grey level at `width` columns, less its blur, zero mean.
cv::Mat FineTexture(const cv::Mat& image, const LostTurnOptions& o) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const int width = std::min(o.small_width_px, image.cols);
  const int height = std::max(1, static_cast<int>(std::lround(image.rows * static_cast<double>(width) / image.cols)));
  cv::Mat small, blurred;
  cv::resize(grey, small, cv::Size(width, height), 0.0, 0.0, cv::INTER_AREA);
  small.convertTo(small, CV_32F);
  cv::GaussianBlur(small, blurred, cv::Size(0, 0), o.texture_sigma_px);
  cv::Mat texture = small - blurred;
  texture -= cv::mean(texture)[0];
  return texture;
}

}  // namespace

cv::Mat ViewTexture(const cv::Mat& image, const LostTurnOptions& options) {
  ValidateOptions(options);
  ValidateImage(image);
  return FineTexture(image, options);
}

double TextureCorrelationOf(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size()) throw InputError("", "image", "the two images differ in size");
  const double norm = std::sqrt(a.dot(a) * b.dot(b));
  return norm > 0.0 ? a.dot(b) / norm : 0.0;
}

double TextureCorrelation(const cv::Mat& before, const cv::Mat& after, const LostTurnOptions& options) {
  ValidateOptions(options);
  ValidateImage(before);
  ValidateImage(after);
  if (before.size() != after.size()) throw InputError("", "image", "the two images differ in size");
  return TextureCorrelationOf(FineTexture(before, options), FineTexture(after, options));
}

bool ViewUnchanged(const cv::Mat& before, const cv::Mat& after, const LostTurnOptions& options) {
  return options.enabled && TextureCorrelation(before, after, options) >= options.min_correlation;
}

}  // namespace rovio
