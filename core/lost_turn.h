#pragma once

// A Rovio loses turn commands (docs: "motion in pulses, lost commands"): the
// robot then takes the next image from where it took the last. The feature
// estimators cannot say so: told the commanded turn, they search only the
// columns a turn of that size can overlap, and a plain or dim view gives them
// too few features anyway. Two images of one pose differ only by sensor noise
// and JPEG, so their fine texture (the image less its blur, at a quarter of
// the size) correlates almost perfectly; after a 20 degree turn it does not.
// Measured on the built-in worlds' scans (both robots, 33-50 turns each): a
// lost turn 0.97-0.995, a real turn at most 0.69; in the lab, 2 degrees
// already fall below the threshold (tests/rotation_estimation_test.cc).

#include <opencv2/core.hpp>

namespace rovio {

struct LostTurnOptions {
  bool enabled = true;
  double min_correlation = 0.85;  // texture correlation of an unchanged view
  int small_width_px = 160;       // the images are compared at this width
  double texture_sigma_px = 3.0;  // blur removed from the small image (shading, exposure)
};

// Zero-mean normalised correlation of the two images' fine texture at zero
// shift (1: the same view). Both BGR or grey, the same size; InputError
// otherwise or for bad options. 0 when either has no texture.
double TextureCorrelation(const cv::Mat& before, const cv::Mat& after, const LostTurnOptions& options = {});

// Whether the view did not change between the two images: the turn between
// them was lost.
bool ViewUnchanged(const cv::Mat& before, const cv::Mat& after, const LostTurnOptions& options = {});

// The same on textures computed once per image (a scan compares each image
// with the one before it and the one after it).
cv::Mat ViewTexture(const cv::Mat& image, const LostTurnOptions& options = {});  // zero-mean, CV_32F
double TextureCorrelationOf(const cv::Mat& before_texture, const cv::Mat& after_texture);

}  // namespace rovio
