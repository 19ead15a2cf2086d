#pragma once

// Colour-classifier confusions on classify's pixel samples. The metrics of a
// confusion (per-class precision / recall / IoU / F1, per-image IoU) live in
// eval/color_metrics.h, included here for the users of this header.

#include <cstdint>
#include <functional>
#include <vector>

#include "classify/pixel_samples.h"
#include "eval/color_metrics.h"

namespace rovio {

// Distinct colours of merged counts (sorted by colour, as MergeColorCounts gives).
std::vector<uint32_t> DistinctColors(const std::vector<ColorCount>& merged);

// Confusion of a classifier on merged counts: `predict` gets each distinct
// colour once (in DistinctColors order) and returns one label per colour.
ConfusionMatrix EvaluateColors(const std::vector<ColorCount>& merged, int labels,
                               const std::function<std::vector<int>(const std::vector<uint32_t>&)>& predict);

// The same pooled confusion, and each image's own from the same predictions
// (every distinct colour is still predicted once). `merged` must be
// MergeColorCounts(images).
struct ImageConfusions {
  ConfusionMatrix pooled;
  std::vector<ImageConfusion> images;  // in the order of `images`, id = frame id
};
ImageConfusions EvaluateColorsPerImage(const std::vector<ColorCount>& merged,
                                       const std::vector<const LabelledImage*>& images, int labels,
                                       const std::function<std::vector<int>(const std::vector<uint32_t>&)>& predict);

}  // namespace rovio
