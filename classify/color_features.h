#pragma once

// What a pixel's colour looks like to the classifier: three features of its
// 8-bit R, G, B, in one of these spaces, then scaled (FeatureScaling) to zero
// mean and unit spread on the training samples, as libsvm's guide asks.
//
//  - rgb:    R, G, B / 255 (the first paper's).
//  - hsv:    the HSV cone as a point: (S cos H, S sin H, V), S and V in 0..1.
//            Hue is an angle; as a point on the colour wheel it has no seam at
//            red (orange cones sit near 0 / 360 degrees) and an unsaturated
//            colour, whose hue is noise, lands near the axis.
//  - chroma: rg chromaticity r = R / (R + G + B), g = G / (R + G + B), plus the
//            brightness (R + G + B) / 765: the chromaticity does not change with
//            the exposure, which the colours set varies by up to +-60 %.
//  - nrgb:   normalised rgb R / (R + G + B), G / (R + G + B), B / (R + G + B):
//            chromaticity only, no brightness at all (the three sum to 1, so they
//            span a plane; the SVM does not mind). Black is (1/3, 1/3, 1/3).
//
// The runtime never computes features: the colour table is compiled per RGB
// cell (classify/color_table_builder.h), so a new space needs nothing there.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/json_fields.h"

namespace rovio {

enum class ColorFeatures { kRgb, kHsv, kChroma, kNrgb };
// Every space, in the order the automatic choice tries them.
inline constexpr ColorFeatures kAllColorFeatures[] = {ColorFeatures::kRgb, ColorFeatures::kHsv, ColorFeatures::kChroma,
                                                      ColorFeatures::kNrgb};

inline constexpr int kFeatureCount = 3;
using FeatureVector = std::array<double, kFeatureCount>;

const char* ColorFeaturesName(ColorFeatures features);  // "rgb" / "hsv" / "chroma" / "nrgb"
// Throws InputError(file, field, ...) for an unknown name.
ColorFeatures ParseColorFeatures(const std::string& name, const std::string& file, const std::string& field);
std::string ColorFeaturesChoices();  // "rgb|hsv|chroma|nrgb"

// Channels in 0..255; doubles so that a table cell's centre (e.g. 1.5) can be used.
FeatureVector RawFeatures(double r, double g, double b, ColorFeatures features);

// Packed 8-bit colour: r << 16 | g << 8 | b.
inline uint32_t PackRgb(int r, int g, int b) { return (uint32_t(r) << 16) | (uint32_t(g) << 8) | uint32_t(b); }
inline int RedOf(uint32_t rgb) { return (rgb >> 16) & 0xff; }
inline int GreenOf(uint32_t rgb) { return (rgb >> 8) & 0xff; }
inline int BlueOf(uint32_t rgb) { return rgb & 0xff; }

// Per feature: (x - mean) / scale.
struct FeatureScaling {
  FeatureVector mean{0.0, 0.0, 0.0};
  FeatureVector scale{1.0, 1.0, 1.0};

  FeatureVector Apply(const FeatureVector& raw) const;
  Json ToJson() const;
};

// Mean and standard deviation of `raw` (a feature with no spread keeps scale 1).
FeatureScaling FitFeatureScaling(const std::vector<FeatureVector>& raw);

// A colour space plus its fitted scaling: colour in, scaled features out.
struct FeatureMap {
  ColorFeatures space = ColorFeatures::kRgb;
  FeatureScaling scaling;

  FeatureVector operator()(double r, double g, double b) const { return scaling.Apply(RawFeatures(r, g, b, space)); }
  FeatureVector operator()(uint32_t rgb) const { return (*this)(RedOf(rgb), GreenOf(rgb), BlueOf(rgb)); }
};

}  // namespace rovio
