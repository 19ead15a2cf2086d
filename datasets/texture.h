#pragma once

// Procedural surface textures of the synthetic world (carpet, painted walls with
// posters, cardboard with print, ribbed plastic, wood, fabric, metal, tiles with
// grout, hardwood planks), drawn
// with OpenCV from a seed and sampled with mip levels so that distant carpet
// does not sparkle. Texels are linear RGB floats; textures repeat.

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <vector>

#include "datasets/scene.h"

namespace rovio {

class Texture {
 public:
  // Texture for `material`; null for materials drawn without a map (plain, chessboard).
  static std::shared_ptr<const Texture> Generate(const Material& material, uint64_t seed);

  // Colour at surface coordinates (s_m along the surface, t_m up or across it),
  // averaged over a footprint of about `footprint_m` (the size of one sample).
  cv::Vec3f Sample(float s_m, float t_m, float footprint_m) const;

  int levels() const { return static_cast<int>(levels_.size()); }
  const cv::Mat3f& level(int i) const { return levels_[i]; }
  double texel_m() const { return texel_m_; }

 private:
  Texture(const cv::Mat3f& base, double texel_m);

  std::vector<cv::Mat3f> levels_;
  float texel_m_;
  float inv_texel_m_;
};

}  // namespace rovio
