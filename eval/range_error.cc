#include "eval/range_error.h"

#include <algorithm>
#include <cmath>

namespace rovio {
namespace {

RangeBand Band(const std::string& label, const std::string& unit, double from_m, double to_m) {
  RangeBand band;
  band.label = label;
  band.unit = unit;
  band.from_m = from_m;
  band.to_m = to_m;
  return band;
}

// Bands from consecutive edges; `labels` has one more entry than `edges` (the
// open first and last bands). A distance on an edge belongs to the upper band.
std::vector<RangeBand> BandsFromEdges(const std::vector<double>& edges_m, const std::vector<std::string>& labels,
                                      const std::string& unit) {
  std::vector<RangeBand> bands;
  double from = 0.0;
  for (size_t i = 0; i < labels.size(); ++i) {
    const double to = i < edges_m.size() ? edges_m[i] : std::numeric_limits<double>::infinity();
    bands.push_back(Band(labels[i], unit, from, to));
    from = to;
  }
  return bands;
}

}  // namespace

// "< 2 ft" [0, 2 ft), "2-3 ft" [2, 3) ft, ..., "> 10 ft" [10 ft, inf).
std::vector<RangeBand> PaperFootBands() {
  return BandsFromEdges({2 * kFootM, 3 * kFootM, 4 * kFootM, 6 * kFootM, 10 * kFootM},
                        {"< 2 ft", "2-3 ft", "3-4 ft", "4-6 ft", "6-10 ft", "> 10 ft"}, "ft");
}

std::vector<RangeBand> MetricBands() {
  return BandsFromEdges({0.5, 1.0, 1.5, 2.0, 3.0},
                        {"< 0.5 m", "0.5-1.0 m", "1.0-1.5 m", "1.5-2.0 m", "2.0-3.0 m", "> 3.0 m"}, "m");
}

// Chosen by the band's label; the 4-6 ft band takes the paper's "about 1 ft
// at 6 ft" as 12-12 in.
PaperFigure PaperFigureFor(const RangeBand& band) {
  PaperFigure figure;
  if (band.label == "< 2 ft") {
    figure.low_in = 1.0, figure.high_in = 2.0, figure.text = "1-2 in";
  } else if (band.label == "3-4 ft") {
    figure.low_in = 3.0, figure.high_in = 4.0, figure.text = "3-4 in";
  } else if (band.label == "4-6 ft") {
    figure.low_in = 12.0, figure.high_in = 12.0, figure.text = "~1 ft";
  } else if (band.label == "> 10 ft") {
    figure.relative_low = 1.0, figure.text = "> 100 %";
  }
  return figure;
}

// predicted_rms_m pools the ranged samples (finite range) with a finite
// predicted sigma; samples without a finite truth belong to no band.
std::vector<RangeBandStats> RangeStatsByBand(const std::vector<RangeSample>& samples,
                                             const std::vector<RangeBand>& bands) {
  std::vector<std::string> methods;
  for (const RangeSample& s : samples) {
    if (std::find(methods.begin(), methods.end(), s.method) == methods.end()) methods.push_back(s.method);
  }
  std::vector<RangeBandStats> result;
  for (const std::string& method : methods) {
    for (const RangeBand& band : bands) {
      RangeBandStats stats;
      stats.method = method;
      stats.band = band;
      std::vector<double> errors, truths;
      double sigma_sq = 0.0;
      int sigma_n = 0;
      for (const RangeSample& s : samples) {
        if (s.method != method || !std::isfinite(s.truth_m) || !band.Contains(s.truth_m)) continue;
        if (!std::isfinite(s.range_m)) {
          ++stats.missing;
          continue;
        }
        errors.push_back(s.Error());
        truths.push_back(s.truth_m);
        if (std::isfinite(s.predicted_sigma_m)) sigma_sq += s.predicted_sigma_m * s.predicted_sigma_m, ++sigma_n;
      }
      stats.stats = ComputeErrorStats(errors, truths);
      if (sigma_n > 0) stats.predicted_rms_m = std::sqrt(sigma_sq / sigma_n);
      result.push_back(stats);
    }
  }
  return result;
}

Json RangeBandStatsToJson(const RangeBandStats& stats) {
  Json json = {{"method", stats.method},
               {"band", stats.band.label},
               {"unit", stats.band.unit},
               {"from_m", stats.band.from_m},
               {"to_m", NumberOrNull(stats.band.to_m)},
               {"missing", stats.missing},
               {"predicted_rms_m", NumberOrNull(stats.predicted_rms_m)}};
  json.update(ErrorStatsToJson(stats.stats, "_m"));
  return json;
}

}  // namespace rovio
