#include "datasets/coco_rle.h"

#include "core/error.h"

namespace rovio {

std::vector<int64_t> DecodeRleString(const std::string& text, const std::string& file, const std::string& field) {
  std::vector<int64_t> counts;
  size_t p = 0;
  while (p < text.size()) {
    int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= text.size()) throw InputError(file, field, "compressed RLE string ends inside a count");
      const int c = static_cast<unsigned char>(text[p]) - 48;
      // At most 11 characters (55 bits, far above any mask's pixel count): a 13th shifted past 64 bits.
      if (c < 0 || c > 63 || k > 10) {
        throw InputError(file, field, "not a compressed COCO RLE string (character " + std::to_string(p) + ")");
      }
      x |= static_cast<int64_t>(c & 0x1f) << (5 * k);
      more = (c & 0x20) != 0;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= -(static_cast<int64_t>(1) << (5 * k));  // sign extension
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    // Every count within +-2^50 (no mask has that many pixels), so the sum above cannot overflow.
    if (x > (int64_t{1} << 50) || x < -(int64_t{1} << 50)) {
      throw InputError(file, field, "run length " + std::to_string(x) + " is out of range (character " +
                                        std::to_string(p - 1) + ")");
    }
    counts.push_back(x);
  }
  return counts;
}

cv::Mat RleToMask(const std::vector<int64_t>& counts, int height, int width, const std::string& file,
                  const std::string& field) {
  if (height <= 0 || width <= 0) throw InputError(file, field, "RLE size must be positive");
  const int64_t total = static_cast<int64_t>(height) * width;
  cv::Mat mask = cv::Mat::zeros(height, width, CV_8UC1);
  int64_t at = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] < 0) throw InputError(file, field, "negative run length " + std::to_string(counts[i]));
    if (at + counts[i] > total) {
      throw InputError(file, field,
                       "the runs cover more than the " + std::to_string(height) + "x" + std::to_string(width) +
                           " mask's " + std::to_string(total) + " pixels");
    }
    if (i % 2 == 1) {
      for (int64_t k = at; k < at + counts[i]; ++k)
        mask.at<uint8_t>(static_cast<int>(k % height), static_cast<int>(k / height)) = 255;
    }
    at += counts[i];
  }
  if (at != total) {
    throw InputError(file, field,
                     "the runs cover " + std::to_string(at) + " pixels, the " + std::to_string(height) + "x" +
                         std::to_string(width) + " mask has " + std::to_string(total));
  }
  return mask;
}

}  // namespace rovio
