#include "core/step_perception.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/free_space.h"

namespace rovio {
namespace {

bool Uses(const MethodSet& m, RangingMethod method) {
  return std::find(m.used.begin(), m.used.end(), method) != m.used.end();
}

}  // namespace

MethodSet MethodsFor(const MapperOptions& options) {
  const bool curves = options.models == RangeModels::kCurves;
  MethodSet m;
  m.down = curves ? RangingMethod::kGroundDown : RangingMethod::kFlatFloorDown;
  m.up = curves ? RangingMethod::kGroundUp : RangingMethod::kFlatFloorUp;
  m.stereo = curves ? RangingMethod::kStereoCurve : RangingMethod::kStereoGeometric;
  switch (options.fusion) {
    case FusionRule::kDown: m.used = {m.down}; break;
    case FusionRule::kUp: m.used = {m.up}; break;
    case FusionRule::kStereo: m.used = {m.stereo}; break;
    case FusionRule::kHeads: m.used = {m.down, m.up}; break;
    default: m.used = {m.down, m.up, m.stereo}; break;
  }
  return m;
}

StepPerception::StepPerception(const RobotParams& params, const std::string& params_file,
                               const MapperOptions& options)
    : params_(params),
      options_(options),
      methods_(MethodsFor(options)),
      ranger_(params, LoadRangingSection(params, params_file), options.ranging),
      layout_(SegmentLayoutOf(params, options.segments)),
      flat_down_(params, Head::kDown),
      flat_up_(params, Head::kUp),
      head_checker_(params, [&] {
        HeadAgreementOptions o = options.head_agreement;
        o.row_noise_px = ranger_.row_noise_px();
        return o;
      }()),
      floor_marks_(params, options.floor_marks) {
  // A curve method needs its curve: fail now, before any image is read.
  for (RangingMethod method : methods_.used) {
    const std::vector<double> none(params.width, std::numeric_limits<double>::quiet_NaN());
    ranger_.Range(method, none, none);
  }
  const ShiftRange shifts = StereoShiftRange(params, 0.25, 6.0);
  stereo_.min_shift_px = shifts.min_px;
  stereo_.max_shift_px = shifts.max_px;
  stereo_.edges = options.edges;
  down_edges_.edges = options.edges;
  down_edges_.ignore_bottom_rows = options.false_edge_rows;
  down_edges_.weak = options.weak_edges;
  up_edges_.edges = options.edges;
  up_edges_.weak = options.weak_edges;
  floor_ = options.floor;
}

StepPerception::Observation StepPerception::Observe(const cv::Mat& down, const cv::Mat& up,
                                                    StageTimes* timing) const {
  std::vector<double> rows_down, rows_up, stereo_down, stereo_up, seen_down, seen_up;
  std::optional<ScopedStageTimer> obstacles_timer(std::in_place, timing, "obstacles");
  Observation out;
  if (options_.obstacles == ObstacleMethod::kEdges) {
    EdgeMap down_map, up_map;
    cv::Mat down_floor, up_floor;  // the weak-edge search's floor masks
    cv::Mat down_weak, up_weak;    // and edge maps (empty: the paper's edges were the boundaries')
    if (Uses(methods_, methods_.stereo)) {
      StereoEdgeMatch match = MatchStereoEdges(up, down, stereo_);
      WeakEdgeRows d = LowestContactRows(down, match.down_edges, options_.false_edge_rows, options_.weak_edges, true);
      WeakEdgeRows u = LowestContactRows(up, match.up_edges, 0, options_.weak_edges, stereo_.edges.subpixel);
      rows_down = std::move(d.row_px);
      rows_up = std::move(u.row_px);
      down_floor = std::move(d.floor_mask);
      up_floor = std::move(u.floor_mask);
      down_weak = std::move(d.weak_edges);
      up_weak = std::move(u.weak_edges);
      // The paper's pair: the up image's lowest edge and its match below it.
      stereo_down = std::move(match.row_down_px);
      stereo_up = std::move(match.row_up_px);
      down_map = std::move(match.down_edges);
      up_map = std::move(match.up_edges);
    } else {
      EdgeBoundary d = FindEdgeBoundary(down, down_edges_);
      EdgeBoundary u = FindEdgeBoundary(up, up_edges_);  // also the rotation estimator's hints
      rows_down = std::move(d.row_px);
      rows_up = std::move(u.row_px);
      down_map = std::move(d.edges);
      up_map = std::move(u.edges);
      down_floor = std::move(d.floor_mask);
      up_floor = std::move(u.floor_mask);
      down_weak = std::move(d.weak_edges);
      up_weak = std::move(u.weak_edges);
    }
    if (options_.head_check) {
      out.head_check = head_checker_.Check(rows_down, down_map, rows_up, up_map);
      if (options_.floor_marks.enabled) {
        const FloorMarkEdges down_edges{down_weak.empty() ? &down_map.edges : &down_weak, &down_map};
        const FloorMarkEdges up_edges{up_weak.empty() ? &up_map.edges : &up_weak, &up_map};
        RemoveFloorMarks(floor_marks_.Find(out.head_check, down_edges, up_edges), out.head_check);
      }
      rows_down = out.head_check.down.rows_px;
      rows_up = out.head_check.up.rows_px;
      // Stereo triangulates the boundaries both heads agreed on (the paper's
      // pairing, the first down edge in a shift window, takes whatever edge it
      // meets: 22 cm median error at 3-4 ft on a baseboard room).
      if (!stereo_down.empty()) {
        for (size_t u = 0; u < stereo_down.size(); ++u) {
          stereo_down[u] = out.head_check.down.verdicts[u] == HeadVerdict::kAgreed
                               ? rows_down[u]
                               : std::numeric_limits<double>::quiet_NaN();
        }
        stereo_up = rows_up;
      }
      SeenFloor seen = FindSeenFloor(head_checker_, out.head_check, down_floor, up_floor,
                                     options_.weak_edges.mask_scale, options_.seen_floor);
      seen_down = std::move(seen.down_rows_px);
      seen_up = std::move(seen.up_rows_px);
    }
  } else {
    rows_down = SegmentFloor(down, floor_).row_px;
    rows_up = SegmentFloor(up, floor_).row_px;
    stereo_down = rows_down;
    stereo_up = rows_up;
  }
  obstacles_timer.reset();
  const ScopedStageTimer ranging_timer(timing, "ranging");
  std::vector<SegmentRanges> segments;
  for (RangingMethod method : methods_.used) {
    const bool stereo = method == methods_.stereo;
    ColumnRanges columns = ranger_.Range(method, stereo ? stereo_down : rows_down, stereo ? stereo_up : rows_up);
    segments.push_back(SegmentColumns(columns, layout_));
    out.columns.push_back(std::move(columns));
  }
  // Columns without a boundary clear as far as both heads see floor, each from its own head.
  if (!seen_down.empty()) {
    for (RangingMethod method : {RangingMethod::kFlatFloorDown, RangingMethod::kFlatFloorUp}) {
      out.seen_floor.push_back(ranger_.Range(method, seen_down, seen_up));
    }
  }
  if (options_.fusion == FusionRule::kPaper) {
    out.fused = FusePaperRule(segments[0], segments[1], segments[2], ranger_.ranging());
  } else if (options_.fusion == FusionRule::kBands) {
    out.fused = FuseByBands(segments, ranger_.ranging());
  } else {
    out.fused = FuseInverseVariance(segments, ranger_.ranging());
  }
  // The down head's own flat-floor ranges: those of its flat-floor method when
  // it ran (the same computation, from the same rows), else computed here.
  const auto down_flat = std::find_if(out.columns.begin(), out.columns.end(),
                                      [](const ColumnRanges& c) { return c.method == RangingMethod::kFlatFloorDown; });
  out.down_ranges_m = down_flat != out.columns.end() ? down_flat->range_m : flat_down_.ColumnRangesM(rows_down);
  out.up_ranges_m = flat_up_.ColumnRangesM(rows_up);
  out.down_rows_px = std::move(rows_down);
  out.up_rows_px = std::move(rows_up);
  if (Uses(methods_, methods_.stereo)) {
    out.stereo_down_rows_px = std::move(stereo_down);
    out.stereo_up_rows_px = std::move(stereo_up);
  }
  return out;
}

}  // namespace rovio
