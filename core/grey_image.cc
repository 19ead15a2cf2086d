#include "core/grey_image.h"

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace rovio {

cv::Mat GreyImage(const cv::Mat& image, const std::string& field) {
  if (image.depth() != CV_8U) {
    throw InputError("", field, "unsupported image type (expected 8-bit grey, BGR or BGRA)");
  }
  cv::Mat grey;
  switch (image.channels()) {
    case 1:
      return image;
    case 3:
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
      return grey;
    case 4:
      cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
      return grey;
    default:
      throw InputError("", field, "unsupported image type (expected 8-bit grey, BGR or BGRA)");
  }
}

}  // namespace rovio
