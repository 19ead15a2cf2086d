#include "classify/color_features.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace rovio {

const char* ColorFeaturesName(ColorFeatures features) {
  switch (features) {
    case ColorFeatures::kHsv:
      return "hsv";
    case ColorFeatures::kChroma:
      return "chroma";
    case ColorFeatures::kNrgb:
      return "nrgb";
    case ColorFeatures::kRgb:
      break;
  }
  return "rgb";
}

std::string ColorFeaturesChoices() { return "rgb|hsv|chroma|nrgb"; }

ColorFeatures ParseColorFeatures(const std::string& name, const std::string& file, const std::string& field) {
  if (name == "rgb") return ColorFeatures::kRgb;
  if (name == "hsv") return ColorFeatures::kHsv;
  if (name == "chroma") return ColorFeatures::kChroma;
  if (name == "nrgb") return ColorFeatures::kNrgb;
  throw InputError(file, field, "unknown value \"" + name + "\" (expected " + ColorFeaturesChoices() + ")");
}

FeatureVector RawFeatures(double r, double g, double b, ColorFeatures features) {
  switch (features) {
    case ColorFeatures::kHsv: {
      const double max = std::max({r, g, b}), min = std::min({r, g, b});
      const double v = max / 255.0;
      const double s = max > 0.0 ? (max - min) / max : 0.0;
      double h = 0.0;  // radians
      if (max > min) {
        const double d = max - min;
        if (max == r)
          h = (g - b) / d;
        else if (max == g)
          h = 2.0 + (b - r) / d;
        else
          h = 4.0 + (r - g) / d;
        h *= M_PI / 3.0;
      }
      return {s * std::cos(h), s * std::sin(h), v};
    }
    case ColorFeatures::kChroma: {
      const double sum = r + g + b;
      if (sum <= 0.0) return {1.0 / 3.0, 1.0 / 3.0, 0.0};
      return {r / sum, g / sum, sum / 765.0};
    }
    case ColorFeatures::kNrgb: {
      const double sum = r + g + b;
      if (sum <= 0.0) return {1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
      return {r / sum, g / sum, b / sum};
    }
    case ColorFeatures::kRgb:
      break;
  }
  return {r / 255.0, g / 255.0, b / 255.0};
}

FeatureVector FeatureScaling::Apply(const FeatureVector& raw) const {
  FeatureVector out;
  for (int k = 0; k < kFeatureCount; ++k) out[k] = (raw[k] - mean[k]) / scale[k];
  return out;
}

Json FeatureScaling::ToJson() const { return {{"mean", mean}, {"scale", scale}}; }

FeatureScaling FitFeatureScaling(const std::vector<FeatureVector>& raw) {
  FeatureScaling scaling;
  if (raw.empty()) return scaling;
  for (int k = 0; k < kFeatureCount; ++k) {
    double sum = 0.0;
    for (const FeatureVector& x : raw) sum += x[k];
    const double mean = sum / raw.size();
    double square = 0.0;
    for (const FeatureVector& x : raw) square += (x[k] - mean) * (x[k] - mean);
    const double sd = std::sqrt(square / raw.size());
    scaling.mean[k] = mean;
    scaling.scale[k] = sd > 1e-12 ? sd : 1.0;
  }
  return scaling;
}

}  // namespace rovio
