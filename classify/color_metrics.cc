#include "classify/color_metrics.h"

#include <algorithm>
#include <stdexcept>

namespace rovio {

std::vector<uint32_t> DistinctColors(const std::vector<ColorCount>& merged) {
  std::vector<uint32_t> colors;
  for (const ColorCount& c : merged) {
    if (colors.empty() || colors.back() != c.rgb) colors.push_back(c.rgb);
  }
  return colors;
}

ConfusionMatrix EvaluateColors(const std::vector<ColorCount>& merged, int labels,
                               const std::function<std::vector<int>(const std::vector<uint32_t>&)>& predict) {
  const std::vector<uint32_t> colors = DistinctColors(merged);
  const std::vector<int> predicted = predict(colors);
  if (predicted.size() != colors.size()) throw std::logic_error("EvaluateColors: one prediction per colour");
  ConfusionMatrix confusion(labels);
  size_t k = 0;
  for (const ColorCount& c : merged) {
    while (colors[k] != c.rgb) ++k;
    if (c.label < labels) confusion.Add(c.label, predicted[k], c.count);
  }
  return confusion;
}

ImageConfusions EvaluateColorsPerImage(const std::vector<ColorCount>& merged,
                                       const std::vector<const LabelledImage*>& images, int labels,
                                       const std::function<std::vector<int>(const std::vector<uint32_t>&)>& predict) {
  std::vector<uint32_t> colors;
  std::vector<int> predicted;
  ImageConfusions out;
  out.pooled = EvaluateColors(merged, labels, [&](const std::vector<uint32_t>& distinct) {
    colors = distinct;
    predicted = predict(distinct);
    return predicted;
  });
  for (const LabelledImage* image : images) {
    ImageConfusion confusion{image->frame_id, ConfusionMatrix(labels)};
    for (const ColorCount& c : image->colors) {
      const auto it = std::lower_bound(colors.begin(), colors.end(), c.rgb);
      if (it == colors.end() || *it != c.rgb) throw std::logic_error("EvaluateColorsPerImage: a colour not in merged");
      if (c.label < labels) confusion.confusion.Add(c.label, predicted[it - colors.begin()], c.count);
    }
    out.images.push_back(std::move(confusion));
  }
  return out;
}

}  // namespace rovio
