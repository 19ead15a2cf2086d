#include "core/free_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/floor_segmentation.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The floor ends (no margin) of the columns without a boundary (kNone) or
// whose boundary was a mark on the floor (the floor goes on beyond it).
std::vector<double> EndsWithoutBoundary(const cv::Mat& mask, const HeadCheck& check, int scale) {
  const int width = static_cast<int>(check.verdicts.size());
  std::vector<double> rows = FloorEndRows(mask, width, scale, 0);
  for (int u = 0; u < width; ++u) {
    if (check.verdicts[u] != HeadVerdict::kNone && check.verdicts[u] != HeadVerdict::kFloorMark) rows[u] = kNaN;
  }
  return rows;
}

// Whether `other` agreed in one of the columns next to `column` too.
bool AgreedNear(const HeadCheck& other, int column) {
  for (int c = std::max(0, column - 1); c <= std::min(static_cast<int>(other.verdicts.size()) - 1, column + 1); ++c) {
    if (other.verdicts[c] == HeadVerdict::kAgreed) return true;
  }
  return false;
}

// The rows of `ends` that agree both ways: the other head's end projects back
// onto this one as well (projecting from the higher head shrinks a
// disagreement by the ratio of row rates, and mask rows are coarse). Moved
// `margin_px` down.
std::vector<double> Agreed(const HeadCheck& ends, const HeadCheck& other, double margin_px) {
  std::vector<double> rows(ends.rows_px.size(), kNaN);
  for (size_t u = 0; u < rows.size(); ++u) {
    if (ends.verdicts[u] == HeadVerdict::kAgreed && AgreedNear(other, ends.other_columns[u])) {
      rows[u] = ends.rows_px[u] + margin_px;
    }
  }
  return rows;
}

}  // namespace

std::vector<double> FloorEndRows(const cv::Mat& mask, int width, int scale, int margin_mask_rows) {
  if (mask.empty() || mask.type() != CV_8UC1) throw InputError("", "floor_mask", "expected a non-empty CV_8UC1 mask");
  if (scale < 1 || (width + scale - 1) / scale > mask.cols || width < 1) {
    throw InputError("", "floor_mask",
                     "mask of " + std::to_string(mask.cols) + " columns at 1/" + std::to_string(scale) +
                         " does not cover " + std::to_string(width) + " columns");
  }
  // FloorBoundaryRows: the border v + 0.5 in mask rows, above the last floor row.
  const std::vector<double> mask_rows = FloorBoundaryRows(mask);
  std::vector<double> rows(width, kNaN);
  for (int u = 0; u < width; ++u) {
    const double border = mask_rows[std::min(mask.cols - 1, u / scale)];
    if (!std::isfinite(border)) continue;
    // Mask coordinate y is full-image row (y + 0.5) scale - 0.5.
    rows[u] = (border + margin_mask_rows + 0.5) * scale - 0.5;
  }
  return rows;
}

SeenFloor FindSeenFloor(const HeadAgreementChecker& checker, const HeadAgreement& boundaries, const cv::Mat& down_mask,
                        const cv::Mat& up_mask, int scale, const SeenFloorOptions& options) {
  const size_t width = boundaries.down.verdicts.size();
  SeenFloor out;
  out.down_rows_px.assign(width, kNaN);
  out.up_rows_px.assign(width, kNaN);
  if (!options.enabled || down_mask.empty() || up_mask.empty()) return out;
  // A mask row spans `scale` image rows: its rounding is uniform over them.
  const double row_noise_px = scale / std::sqrt(12.0);
  // The ends are checked as they are, then moved nearer.
  out.check = checker.CheckRows(EndsWithoutBoundary(down_mask, boundaries.down, scale),
                                EndsWithoutBoundary(up_mask, boundaries.up, scale), row_noise_px);
  const double margin_px = static_cast<double>(options.margin_mask_rows) * scale;
  out.down_rows_px = Agreed(out.check.down, out.check.up, margin_px);
  out.up_rows_px = Agreed(out.check.up, out.check.down, margin_px);
  return out;
}

}  // namespace rovio
