#pragma once

// 8-bit grey from the images the feature methods take.

#include <opencv2/core.hpp>

#include <string>

namespace rovio {

// An 8-bit grey, BGR or BGRA image as 8-bit grey (grey input is returned as
// it is, not copied). InputError naming `field` for any other type.
cv::Mat GreyImage(const cv::Mat& image, const std::string& field);

}  // namespace rovio
