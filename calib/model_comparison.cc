#include "calib/model_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/error.h"
#include "core/text_format.h"

namespace rovio {
namespace {

constexpr std::array<FitModel, 3> kCurveModels = {FitModel::kExp1, FitModel::kExp2, FitModel::kExp2c};

std::vector<FloorObservation> ObservationsOf(const std::vector<DistanceSample>& samples) {
  std::vector<FloorObservation> observations;
  for (const DistanceSample& s : samples) {
    if (s.down) observations.push_back(*s.down);
    if (s.up) observations.push_back(*s.up);
  }
  return observations;
}

bool AllEqual(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [&](double v) { return v == values.front(); });
}

RangePrediction MakePrediction(const std::string& model, const DistanceSample& sample, const std::string& id,
                               double distance_m, double predicted_m) {
  RangePrediction p;
  p.model = model;
  p.group = sample.group;
  p.id = id;
  p.distance_m = distance_m;
  p.predicted_m = std::isfinite(predicted_m) ? predicted_m : kNaN;
  p.error_m = p.predicted_m - distance_m;
  return p;
}

}  // namespace

std::string RangeModel::Name() const {
  if (!curve) return RangingMethodName(method);
  return std::string(CurveKindName(CurveKindOf(method))) + ":" + FitModelName(*curve);
}

CurveKind CurveKindOf(RangingMethod method) {
  for (CurveKind kind : kCurveKinds) {
    if (MethodOfCurve(kind) == method) return kind;
  }
  throw InputError("", "method", std::string("'") + RangingMethodName(method) + "' is not a curve method");
}

std::vector<RangeModel> AllRangeModels() {
  std::vector<RangeModel> models = {{RangingMethod::kFlatFloorDown, std::nullopt},
                                    {RangingMethod::kFlatFloorUp, std::nullopt},
                                    {RangingMethod::kStereoGeometric, std::nullopt}};
  for (CurveKind kind : kCurveKinds) {
    for (FitModel model : kCurveModels) models.push_back({MethodOfCurve(kind), model});
  }
  return models;
}

std::vector<DistanceBand> BandsWithEdges(const std::vector<double>& edges_m) {
  std::vector<DistanceBand> bands;
  double from = 0.0;
  for (size_t i = 0; i <= edges_m.size(); ++i) {
    DistanceBand band;
    band.from_m = from;
    band.to_m = i < edges_m.size() ? edges_m[i] : std::numeric_limits<double>::infinity();
    band.label = i < edges_m.size() ? FixedDigits(band.from_m, 2) + "-" + FixedDigits(band.to_m, 2) + " m"
                                    : "over " + FixedDigits(band.from_m, 2) + " m";
    bands.push_back(band);
    if (i < edges_m.size()) from = edges_m[i];
  }
  return bands;
}

CurveData CurveDataOf(const std::vector<DistanceSample>& samples, CurveKind kind) {
  CurveData data;
  for (const DistanceSample& s : samples) {
    if (kind == CurveKind::kGroundDown && s.down) {
      data.x.push_back(s.down->row_px);
      data.y.push_back(s.down->distance_m);
    } else if (kind == CurveKind::kGroundUp && s.up) {
      data.x.push_back(s.up->row_px);
      data.y.push_back(s.up->distance_m);
    } else if (kind == CurveKind::kStereo && s.HasStereo()) {
      data.x.push_back(*s.pair_up_row_px - s.down->row_px);
      data.y.push_back(s.down->distance_m);
    } else {
      continue;
    }
    data.group.push_back(s.group);
  }
  return data;
}

FittedModels FitModels(const std::vector<DistanceSample>& samples, const RobotParams& base,
                       const ComparisonOptions& options, const std::string& file) {
  FittedModels fitted;
  const FloorModelFit floor = FitFloorModel(ObservationsOf(samples), base, options.floor, file);
  fitted.params = floor.Apply(base);
  for (const RangeModel& model : AllRangeModels()) {
    if (!model.curve) continue;
    const CurveData data = CurveDataOf(samples, CurveKindOf(model.method));
    const std::string name = model.Name();
    if (static_cast<int>(data.x.size()) < ParameterCount(*model.curve) + 1) {
      fitted.failures[name] = std::to_string(data.x.size()) + " points, fewer than its " +
                              std::to_string(ParameterCount(*model.curve)) + " parameters + 1";
      continue;
    }
    if (AllEqual(data.x)) {
      fitted.failures[name] = "all points have the same x";
      continue;
    }
    try {
      fitted.curves[name] = FitCurve(*model.curve, data.x, data.y, options.curve, file);
    } catch (const InputError& e) {
      fitted.failures[name] = e.problem();
    }
  }
  return fitted;
}

std::vector<RangePrediction> PredictSamples(const FittedModels& models, const std::vector<DistanceSample>& samples,
                                            const ComparisonOptions& options) {
  std::vector<RangePrediction> predictions;
  const double u = std::isfinite(options.centre_column_px) ? options.centre_column_px : models.params.camera.cx;
  const FlatFloorRanging flat_down(models.params, Head::kDown);
  const FlatFloorRanging flat_up(models.params, Head::kUp);
  const StereoRanging stereo(models.params);
  for (const DistanceSample& s : samples) {
    if (s.down) {
      predictions.push_back(MakePrediction("flat_floor_down", s, s.down->id, s.down->distance_m,
                                           flat_down.RangeM(u, s.down->row_px)));
    }
    if (s.up) {
      predictions.push_back(
          MakePrediction("flat_floor_up", s, s.up->id, s.up->distance_m, flat_up.RangeM(u, s.up->row_px)));
    }
    if (s.HasStereo()) {
      const std::string id = s.down->id + "+" + (s.up ? s.up->id : std::string("row_up"));
      predictions.push_back(MakePrediction("stereo_geometric", s, id, s.down->distance_m,
                                           stereo.Triangulate(u, s.down->row_px, u, *s.pair_up_row_px).range_m));
    }
  }
  for (const RangeModel& model : AllRangeModels()) {
    if (!model.curve) continue;
    const std::string name = model.Name();
    const auto it = models.curves.find(name);
    const CurveFit* fit = it == models.curves.end() ? nullptr : &it->second;  // null: not fitted
    // The curve's formula wherever the point lies: a left-out end of the
    // calibrated range is an extrapolation, and that is what is measured.
    const auto value = [&](double x) { return fit ? EvaluateFit(fit->model, fit->params, x) : kNaN; };
    const CurveKind kind = CurveKindOf(model.method);
    for (const DistanceSample& s : samples) {
      if (kind == CurveKind::kGroundDown && s.down) {
        predictions.push_back(MakePrediction(name, s, s.down->id, s.down->distance_m, value(s.down->row_px)));
      } else if (kind == CurveKind::kGroundUp && s.up) {
        predictions.push_back(MakePrediction(name, s, s.up->id, s.up->distance_m, value(s.up->row_px)));
      } else if (kind == CurveKind::kStereo && s.HasStereo()) {
        predictions.push_back(MakePrediction(name, s, s.down->id + "+" + (s.up ? s.up->id : std::string("row_up")),
                                             s.down->distance_m, value(*s.pair_up_row_px - s.down->row_px)));
      }
    }
  }
  return predictions;
}

BandScores ScoreByBand(const std::vector<RangePrediction>& predictions, const std::vector<DistanceBand>& bands) {
  BandScores scores(bands.size());
  std::vector<std::map<std::string, std::vector<double>>> errors(bands.size());
  for (const RangePrediction& p : predictions) {
    for (size_t b = 0; b < bands.size(); ++b) {
      if (!bands[b].Contains(p.distance_m)) continue;
      BandScore& score = scores[b][p.model];
      if (std::isfinite(p.error_m)) {
        errors[b][p.model].push_back(p.error_m);
      } else {
        ++score.missing;
      }
    }
  }
  for (size_t b = 0; b < bands.size(); ++b) {
    for (auto& [model, values] : errors[b]) {
      BandScore& score = scores[b][model];
      score.stats = ComputeErrorStats(values);
      score.count = score.stats.n;
      score.rms_m = score.stats.rmse;
      score.mean_m = score.stats.bias;
      score.max_abs_m = score.stats.max_abs;
    }
  }
  return scores;
}

std::string BestModel(const std::map<std::string, BandScore>& scores, const std::vector<std::string>& allowed) {
  int most = 0;
  for (const std::string& name : allowed) {
    const auto it = scores.find(name);
    if (it != scores.end()) most = std::max(most, it->second.count);
  }
  if (most == 0) return "";
  std::string best;
  double best_rms = std::numeric_limits<double>::infinity();
  for (const std::string& name : allowed) {
    const auto it = scores.find(name);
    if (it == scores.end() || it->second.count < most) continue;
    if (it->second.rms_m < best_rms) {
      best_rms = it->second.rms_m;
      best = name;
    }
  }
  return best;
}

std::vector<std::string> ChooseModelsPerBand(const ModelComparison& comparison, const std::vector<std::string>& allowed,
                                             const std::function<double(double)>& scale, int neighbours) {
  const int n = static_cast<int>(comparison.bands.size());
  std::vector<std::string> chosen(n);
  for (int b = 0; b < n; ++b) {
    const double from = comparison.bands[std::max(0, b - neighbours)].from_m;
    const double to = comparison.bands[std::min(n - 1, b + neighbours)].to_m;
    std::map<std::string, std::vector<double>> scaled;
    for (const RangePrediction& p : comparison.predictions) {
      if (p.distance_m < from || p.distance_m >= to || !std::isfinite(p.error_m)) continue;
      const double s = scale(p.distance_m);
      if (std::isfinite(s) && s > 0.0) scaled[p.model].push_back(p.error_m / s);
    }
    std::map<std::string, BandScore> scores;
    for (const auto& [model, values] : scaled) {
      double squares = 0.0;
      for (double v : values) squares += v * v;
      scores[model].count = static_cast<int>(values.size());
      scores[model].rms_m = std::sqrt(squares / values.size());
    }
    // Only bands that hold samples of their own get a choice of their own.
    bool own = false;
    for (const auto& [model, score] : comparison.scores[b]) own = own || score.count > 0;
    if (own) chosen[b] = BestModel(scores, allowed);
  }
  return chosen;
}

ModelComparison CrossValidate(const std::vector<DistanceSample>& samples, const RobotParams& base,
                              const ComparisonOptions& options, const std::vector<DistanceBand>& bands,
                              const std::string& file, const std::function<void(const std::string&)>& progress) {
  ModelComparison comparison;
  comparison.bands = bands;
  std::set<int> groups;
  for (const DistanceSample& s : samples) groups.insert(s.group);
  int done = 0;
  for (int group : groups) {
    std::vector<DistanceSample> train, held_out;
    for (const DistanceSample& s : samples) (s.group == group ? held_out : train).push_back(s);
    ++comparison.folds;
    FittedModels models;
    try {
      models = FitModels(train, base, options, file);
    } catch (const InputError&) {
      // Too few points left for the flat-floor fit without this distance:
      // its predictions count as missing in the scores.
      ++comparison.failed_folds;
      for (const DistanceSample& s : held_out) {
        if (s.down) comparison.predictions.push_back(MakePrediction("flat_floor_down", s, s.down->id, s.down->distance_m, kNaN));
        if (s.up) comparison.predictions.push_back(MakePrediction("flat_floor_up", s, s.up->id, s.up->distance_m, kNaN));
      }
      continue;
    }
    const std::vector<RangePrediction> predicted = PredictSamples(models, held_out, options);
    comparison.predictions.insert(comparison.predictions.end(), predicted.begin(), predicted.end());
    ++done;
    if (progress && (done % 5 == 0 || done == static_cast<int>(groups.size()))) {
      progress("calibrate: cross-validation " + std::to_string(done) + "/" + std::to_string(groups.size()) +
               " distances left out");
    }
  }
  comparison.scores = ScoreByBand(comparison.predictions, bands);
  std::vector<std::string> names;
  for (const RangeModel& m : AllRangeModels()) names.push_back(m.Name());
  for (const auto& band_scores : comparison.scores) comparison.best.push_back(BestModel(band_scores, names));
  return comparison;
}

}  // namespace rovio
