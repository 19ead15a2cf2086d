#pragma once

// COCO run-length encoding, as pycocotools (maskApi.c) reads it: runs of
// zeros and ones alternately, starting with zeros, over the pixels in
// column-major order (down the first column, then the next); "counts" either
// an array of integers (uncompressed) or pycocotools' compressed string
// (rleToString: 5 bits per character offset by 48, continuation bit 0x20, sign
// bit 0x10, and every count after the second stored as its difference from the
// count two before).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rovio {

// The counts of a compressed string; InputError (naming `file` and `field`)
// when the string is malformed.
std::vector<int64_t> DecodeRleString(const std::string& text, const std::string& file, const std::string& field);

// The counts as a height x width 0/255 mask; InputError when a count is
// negative or they do not add up to height * width.
cv::Mat RleToMask(const std::vector<int64_t>& counts, int height, int width, const std::string& file,
                  const std::string& field);

}  // namespace rovio
