#pragma once

// One scan step's perception, as the runtime mapper does it: the obstacle
// boundary of both heads' images (edges or floor segmentation), every ranging
// method the fusion rule uses on every column, their fusion per segment, and
// each head's own flat-floor ranges (hints for the rotation estimator). What
// does not change between frames (rangers, segment layout, edge options) is
// built once. `rovio evaluate` uses it to range columns exactly as the mapper.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/edge_boundary.h"
#include "core/floor_marks.h"
#include "core/floor_segmentation.h"
#include "core/head_agreement.h"
#include "core/ranging.h"
#include "core/robot_params.h"
#include "core/scan_mapper.h"
#include "core/segments.h"
#include "core/stage_timing.h"

namespace rovio {

// The ranging methods a mapper configuration uses.
struct MethodSet {
  RangingMethod down, up, stereo;
  std::vector<RangingMethod> used;
};
MethodSet MethodsFor(const MapperOptions& options);

class StepPerception {
 public:
  // InputError when a method the options use needs a curve the parameter file lacks.
  StepPerception(const RobotParams& params, const std::string& params_file, const MapperOptions& options);

  struct Observation {
    std::vector<ColumnRanges> columns;  // one per used method
    FusedSegments fused;
    std::vector<double> down_ranges_m;  // per column of each image, from its own camera
    std::vector<double> up_ranges_m;    // (parallax hints for the rotation estimator)
    std::vector<double> down_rows_px;   // the boundary rows they come from
    std::vector<double> up_rows_px;
    // The rows the stereo method paired, per down column (empty when the
    // configuration has no stereo method).
    std::vector<double> stereo_down_rows_px;
    std::vector<double> stereo_up_rows_px;
    // Edges with head_check: what the check said of each head's columns (the
    // rows above are the accepted ones); empty otherwise.
    HeadAgreement head_check;
    // Edges with head_check: columns without a boundary, ranged (flat floor,
    // down head then up head) as far as both heads see floor there
    // (core/free_space.h); rays that only clear. Empty otherwise.
    std::vector<ColumnRanges> seen_floor;
  };

  // `timing` (may be null) gets "obstacles" and "ranging".
  Observation Observe(const cv::Mat& down, const cv::Mat& up, StageTimes* timing = nullptr) const;

  const MethodSet& methods() const { return methods_; }
  const ColumnRanger& ranger() const { return ranger_; }

 private:
  RobotParams params_;
  MapperOptions options_;
  MethodSet methods_;
  ColumnRanger ranger_;
  SegmentLayout layout_;
  FlatFloorRanging flat_down_;
  FlatFloorRanging flat_up_;
  StereoEdgeOptions stereo_;
  EdgeBoundaryOptions down_edges_;
  EdgeBoundaryOptions up_edges_;
  FloorSegmentationOptions floor_;
  HeadAgreementChecker head_checker_;
  FloorMarkFinder floor_marks_;
};

}  // namespace rovio
