#pragma once

// `rovio evaluate`: how good a parameter file is on a dataset, measured
// against whatever truth the dataset has (docs/metrics.md):
//  - ranging: every method the file supports on the calibration frames
//    (measured distance_m) and on every scan column with column truth, pooled
//    in the first paper's feet bands and in metric bands, beside the error the
//    calibration predicted;
//  - rotation: each turn estimator run by the mapper on the scans, per step
//    against pose_truth, with the drift after each full turn;
//  - map: the mapper's map against the true floor plan (scene_truth), the
//    second paper's Table I, the stations' pose errors;
//  - colors: the parameter file's colour table on every labelled frame;
//  - timing: per stage of the mapper's run (kept out of the metrics);
//  - inputs: frames loaded, used and rejected, with the reasons.
// A section without the truth it needs is "not measurable" with the reason;
// it never fails the evaluation. Throws InputError only for inputs that
// cannot be evaluated at all (images of another size than the parameter
// file's, no truth for any section asked for).

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/json_fields.h"
#include "core/robot_params.h"
#include "core/scan_mapper.h"
#include "core/stage_timing.h"
#include "eval/color_metrics.h"
#include "eval/map_comparison.h"
#include "eval/planner_comparison.h"
#include "eval/range_error.h"
#include "eval/rotation_error.h"

namespace rovio {

inline constexpr const char* kEvaluationSections[] = {"ranging", "rotation", "map", "colors", "timing"};
inline constexpr const char* kRotationEstimators[] = {"sift", "orb", "akaze", "surf", "phase", "commanded"};

struct EvaluationOptions {
  std::vector<std::string> sections = {"ranging", "rotation", "map", "colors", "timing"};
  std::vector<std::string> rotation_methods = {"sift", "orb", "akaze", "surf", "phase", "commanded"};
  MapperOptions mapper;  // the map section's run: rovio-mapper's defaults
  // "train" or "test": only the calibration and labelled frames of that split
  // (e.g. the held-out ones of the dataset a file was calibrated or trained
  // on); "" every frame.
  std::string split;
  int threads = 0;       // estimator runs in parallel; 0: one per core (the results do not depend on it)
  std::function<void(const std::string&)> progress;  // may be empty
};

struct SectionState {
  bool requested = false;
  bool measurable = false;
  std::string reason;  // why not measurable ("" when it is)
};

struct RangingEvaluation {
  SectionState state;
  std::vector<std::string> methods;  // in report order
  std::vector<RangeSample> samples;
  // Per source ("calibration": measured placements, the papers' protocol;
  // "scan": every column with column truth, the mapper's situation).
  std::vector<std::string> sources;
  std::map<std::string, std::vector<RangeBandStats>> foot_bands;
  std::map<std::string, std::vector<RangeBandStats>> metric_bands;
  std::string predicted_source;  // where predicted_sigma_m comes from
  int calibration_frames = 0;    // calibration frames with a measured distance
  int calibration_used = 0;      // ... whose base row was found
  int scan_frames = 0;           // scan frames with column truth, ranged
  // Ranging by magnification (source "forward", method "magnification"):
  // forward pairs ranged, their points above the floor, those whose true ray met nothing.
  int forward_pairs = 0;
  int forward_points = 0;
  int forward_without_truth = 0;
};

struct RotationEvaluation {
  SectionState state;
  std::vector<RotationStats> estimators;
  std::map<std::string, std::vector<TurnStep>> steps;  // by estimator
  // After the mapper's loop correction: each step's heading relative to its
  // station's first step, against the truth's (deg), by estimator. What the
  // map is drawn with.
  std::map<std::string, ErrorStats> corrected_heading;
  // The steps a vision method measured (any head or method of the mapper's
  // chain, not the command), by estimator.
  std::map<std::string, ErrorStats> measured_step_error;
};

struct StationError {
  int station = 0;
  double position_error_m = kNaN;
  double heading_error_deg = kNaN;
};

struct MapEvaluation {
  SectionState state;
  MapComparison comparison;
  std::vector<StationError> stations;
  std::vector<Eigen::Vector2d> occupied;    // occupied cell centres (world, m)
  std::vector<Eigen::Vector2d> station_xy;  // where each station scanned from
  FloorPlanTruth truth;
  double cell_m = 0.0;
  cv::Mat picture;  // the mapper's map.png picture, truth drawn over it, false-free cells magenta
  std::string seen_from;  // the viewpoints' poses: "pose_truth" or "mapper estimate"
  std::string settings;  // the mapper settings used, for a person
  // A* and the cell planner on the map, judged against the truth
  // (eval/planner_comparison.h); paths drawn on `picture`.
  PlannerComparison planning;
};

struct ColorEvaluation {
  SectionState state;
  std::string kind;  // "table": the parameter file's compiled colour table
  std::vector<std::string> classes;
  ColorMetrics pooled;
  PerImageColorMetrics per_image;
  int frames = 0;
};

struct StageSummary {
  std::string stage;
  int n = 0;
  double median_ms = kNaN;
  double p90_ms = kNaN;
};

struct TimingEvaluation {
  SectionState state;
  std::vector<StageSummary> stages;
  std::string build_type, compiler, cpu;
};

struct RejectedInput {
  std::string id;
  std::string section;
  std::string reason;
};

struct InputsEvaluation {
  std::map<std::string, int> frames_per_set;
  std::map<std::string, int> used_per_section;
  std::vector<RejectedInput> rejected;
};

struct Evaluation {
  std::string dataset_dir, dataset_name, params_file, robot;
  bool synthetic = false;  // the dataset has truth_params (made by rovio synth)
  std::string split;       // the frames used: "" all, "train", "test"
  RangingEvaluation ranging;
  RotationEvaluation rotation;
  MapEvaluation map;
  ColorEvaluation colors;
  TimingEvaluation timing;
  InputsEvaluation inputs;
};

// InputError for an unknown section or estimator name (field `option`).
void ValidateEvaluationOptions(const EvaluationOptions& options, const std::string& option_sections,
                               const std::string& option_methods);

Evaluation Evaluate(const Dataset& dataset, const RobotParams& params, const std::string& params_file,
                    const EvaluationOptions& options);

// The metrics document (docs/metrics.md): {"format": "rovio-metrics",
// "version": 1, "definitions", "dataset", "params", "sections", "ranging",
// "rotation", "map", "colors", "inputs"}; no timing and no time stamps, so
// the same inputs give the same bytes. `identity` is merged at the top level
// (dataset and params file hashes, from the command).
Json MetricsJson(const Evaluation& evaluation, const Json& identity);
// The definitions that make two metrics files comparable.
Json MetricDefinitionsJson();
Json TimingJson(const Evaluation& evaluation);

}  // namespace rovio
