#pragma once

// Both heads look at the same floor from different heights, so they must agree
// on where an obstacle stands. A floor contact (an obstacle's base, height 0)
// is one floor point for both heads. An edge above the floor (the top of a
// baseboard, a poster, the wall's own top) at height z and distance D has the
// flat-floor range D h / (h - z) from a camera at height h: the two heads then
// disagree, by about D z (1/h_down - 1/h_up) (4 cm per metre and centimetre of
// height for our heads), and the lower head's range runs off to far behind the
// wall. Taken as a range, such an edge draws a ghost wall behind the real one
// and clears the floor through it.
//
// CheckHeadAgreement projects each head's boundary point of every column (the
// floor point of its boundary row) into the other head's image and decides:
//  - agreed: the other head's boundary row in that column is within the
//    predicted error (the row noise carried through the projection, times
//    `sigmas`, plus `min_tolerance_px`);
//  - supported: it is not, but the other image has a gradient there after all
//    (|d/dv| within `support_window_px` of the projected row above
//    `support_factor` times the floor's own gradient level: that image's
//    `support_quantile` of |d/dv| over the floor below its boundary): the other
//    head's edge finder missed a weak contact, or its lowest edge is a floor
//    mark this head does not see;
//  - unseen: the point is outside the other head's image (the down head sees
//    the floor nearer than the up head can): nothing to check it against;
//  - rejected: none of these: the boundary is doubtful and is dropped (no
//    range, no free space).
// docs/obstacle_finding.md ("Head agreement") has the measurements.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/bearing.h"
#include "core/edge_boundary.h"
#include "core/robot_params.h"

namespace rovio {

// Where `other` sees the floor point that `own` sees along `ray` (robot
// frame, pointing down); none when the point is behind `other`'s camera.
// robot_to_other: other.camera_to_robot().inverse().
std::optional<Eigen::Vector2d> FloorPointInOther(const HeadRays& own, const Eigen::Vector3d& ray, const HeadRays& other,
                                                 const Eigen::Isometry3d& robot_to_other);

struct HeadAgreementOptions {
  double sigmas = 3.0;              // agreement within this many predicted standard deviations
  double min_tolerance_px = 1.5;    // plus this (subpixel bias, the heads' different blur scale)
  double row_noise_px = 0.5;        // standard deviation of a boundary row
  double support_window_px = 2.0;   // rows either side of the projected row searched for a gradient
  double support_quantile = 0.9;    // the floor's gradient level: this quantile of |d/dv| on the floor
  double support_factor = 3.0;      // a supporting gradient exceeds this times that level
};

// kFloorMark: agreed, then found to be a mark on the floor (core/floor_marks.h).
enum class HeadVerdict : uint8_t { kNone, kAgreed, kSupported, kUnseen, kRejected, kFloorMark };
// "none" / "agreed" / "supported" / "unseen" / "rejected" / "floor_mark"
const char* HeadVerdictName(HeadVerdict verdict);

struct HeadCheck {
  std::vector<double> rows_px;        // the accepted rows: the input with rejected columns NaN
  std::vector<HeadVerdict> verdicts;  // per column (kNone where the input has no row)
  std::vector<int> other_columns;     // per column: the other image's column of its floor point (-1: none)
  double floor_gradient_level = 0.0;  // the support threshold's reference, Sobel units of 8-bit grey
  int Count(HeadVerdict verdict) const;
};

struct HeadAgreement {
  HeadCheck down;
  HeadCheck up;
};

class HeadAgreementChecker {
 public:
  // InputError for options out of range.
  HeadAgreementChecker(const RobotParams& params, const HeadAgreementOptions& options = {});

  // Boundary rows per column of each head's image (NaN: none) and the edge maps
  // they came from (their dy gives the support). Rows must be `width` long.
  HeadAgreement Check(const std::vector<double>& down_rows_px, const EdgeMap& down_edges,
                      const std::vector<double>& up_rows_px, const EdgeMap& up_edges) const;

  // The same check of any two sets of rows (e.g. where each head sees floor
  // end) with their own row noise and no image to support a disagreeing row:
  // every row is agreed, unseen or rejected.
  HeadAgreement CheckRows(const std::vector<double>& down_rows_px, const std::vector<double>& up_rows_px,
                          double row_noise_px) const;

  const HeadAgreementOptions& options() const { return options_; }

 private:
  HeadCheck CheckHead(const HeadRays& own, const std::vector<double>& own_rows, const HeadRays& other,
                      const std::vector<double>& other_rows, const EdgeMap* other_edges, double other_level,
                      double row_noise_px) const;

  int width_;
  int height_;
  HeadAgreementOptions options_;
  HeadRays down_;
  HeadRays up_;
};

// The floor's gradient level of one image: the `quantile` of |d/dv| (Sobel
// units of 8-bit grey) over the pixels at least 3 rows below each column's
// boundary row (columns without one are skipped), sampled on every second row
// and column. 0 when there is no such pixel.
double FloorGradientLevel(const EdgeMap& edges, const std::vector<double>& rows_px, double quantile);

}  // namespace rovio
