#pragma once

// Range error against distance: ranged samples (one method's range of one
// place whose true distance is known) pooled per distance band. The first
// paper reports its errors in feet bands (1-2 in under 2 ft, 3-4 in at 3-4 ft,
// about 1 ft at 6 ft, over 100 % beyond 10-12 ft); the workbench adds metric
// bands. docs/metrics.md.

#include <limits>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "eval/error_stats.h"

namespace rovio {

inline constexpr double kFootM = 0.3048;
inline constexpr double kInchM = 0.0254;

// One ranged place.
struct RangeSample {
  std::string method;   // "flat_floor_down", "ground_up", "stereo_geometric", "bands", ...
  std::string source;   // "calibration" (a measured placement) or "scan" (a column with column truth)
  std::string id;       // frame id (and column), for the worst cases
  double truth_m = kNaN;           // true horizontal distance from the down camera
  double range_m = kNaN;           // the method's range; NaN: the method gave none (counted as missing)
  double predicted_sigma_m = kNaN; // the calibration's predicted error here (NaN: none)
  double Error() const { return range_m - truth_m; }
};

struct RangeBand {
  std::string label;  // "< 2 ft", "2-3 ft", ..., "0.5-1.0 m"
  std::string unit;   // "ft" or "m": which family the band belongs to
  double from_m = 0.0;
  double to_m = std::numeric_limits<double>::infinity();
  bool Contains(double distance_m) const { return distance_m >= from_m && distance_m < to_m; }
};

// The first paper's bands: < 2, 2-3, 3-4, 4-6, 6-10, > 10 ft.
std::vector<RangeBand> PaperFootBands();
// Metric bands: < 0.5, 0.5-1, 1-1.5, 1.5-2, 2-3, > 3 m.
std::vector<RangeBand> MetricBands();

// What the first paper measured in a feet band, in inches (NaN where it gave
// no figure): < 2 ft 1-2 in, 3-4 ft 3-4 in, 4-6 ft ~12 in (its "about a foot
// at 6 ft"), > 10 ft over 100 % (relative, `relative_low`).
struct PaperFigure {
  double low_in = kNaN;
  double high_in = kNaN;
  double relative_low = kNaN;  // a relative error the paper saw exceeded
  std::string text;            // "1-2 in", "3-4 in", "~1 ft", "> 100 %", ""
};
PaperFigure PaperFigureFor(const RangeBand& band);

struct RangeBandStats {
  std::string method;
  RangeBand band;
  ErrorStats stats;              // of the finite errors of samples in the band
  int missing = 0;               // samples in the band the method could not range
  double predicted_rms_m = kNaN; // sqrt(mean predicted_sigma^2) over the band's ranged samples
};

// For every method in `samples` (in order of first appearance) and every band
// (in order): the stats of the samples whose truth lies in the band. Bands
// with no sample of the method are included with n = 0.
std::vector<RangeBandStats> RangeStatsByBand(const std::vector<RangeSample>& samples,
                                             const std::vector<RangeBand>& bands);

// ranging.bands[] entries: {method, band, unit, from_m, to_m (null for
// infinity), n, missing, bias_m, rmse_m, median_abs_m, p95_abs_m, max_abs_m,
// mean_relative, predicted_rms_m}.
Json RangeBandStatsToJson(const RangeBandStats& stats);

}  // namespace rovio
