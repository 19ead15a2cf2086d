#pragma once

// Floor marks: a rug's border, a tile's grout, a plank's seam. The edge where
// a rug meets the carpet lies on the floor, so both heads' flat-floor ranges
// of it agree and the head agreement check (core/head_agreement.h) passes it
// as an obstacle's base. What lies above the edge tells the two apart: above
// a floor mark there is more floor (the border's inner edge, the rug's
// pattern), above a base an upright face. Take the first horizontal edge a few
// rows above the boundary, read it as a floor point, and look where the other
// head sees that point: a floor edge is there, with the same sign of dy; an
// edge on a face g rows above its base is missed by about
// g * |h_other / h_own - 1| rows (0.6 per row from the down head into the up
// head, 0.375 the other way with the 3.5 in and 6.0 in heads), whatever the
// distance (to first order). The test runs both ways and needs both: a wall
// with two horizontal lines at heights z and 1.6 z (a baseboard) fools the
// down-to-up reading, which maps the first line onto the second, but not the
// up-to-down one, which maps it below the first. Then the columns of one
// boundary vote, so that a single coincidence does not remove a base.
//
// Measured on the built-in worlds' scan poses (rovio-a, both heads, the
// mapper's edges; accepted down-head boundaries within 2 px of the true
// obstacle base, or more than 4 px below it): the rug's false boundaries
// 73 % called floor marks, tiles 7 %; of 330,000 true bases in 12 worlds, 5
// (docs/obstacle_finding.md).

#include <opencv2/core.hpp>

#include <vector>

#include "core/bearing.h"
#include "core/edge_boundary.h"
#include "core/head_agreement.h"
#include "core/robot_params.h"

namespace rovio {

struct FloorMarkOptions {
  bool enabled = true;
  // The edge above the boundary is looked for this many rows above it and
  // further (the readings must be far enough apart to tell: 5 rows are 3 px
  // from the down head, 8 rows 3 px from the up head) ...
  int down_min_gap_px = 5;
  int up_min_gap_px = 8;
  int max_gap_px = 120;  // ... up to this many rows above
  double row_tolerance_px = 1.5;  // the other head's edge within this many rows of the reading
  // Votes: a boundary column is a floor mark when at least min_fraction of
  // the columns within window_px whose boundary continues its row (3 px plus
  // 0.15 px per column) passed the test, and there are at least min_votes.
  int window_px = 10;
  double min_fraction = 0.5;
  int min_votes = 5;
};

// One head's edges as the test reads them.
struct FloorMarkEdges {
  const cv::Mat* edges = nullptr;  // CV_8UC1 edge map the boundaries came from (the weak search's)
  const EdgeMap* gradients = nullptr;  // its Sobel derivatives
};

struct FloorMarks {
  std::vector<char> down;  // per column of each head: its accepted boundary is a floor mark
  std::vector<char> up;
  int Count() const;
};

class FloorMarkFinder {
 public:
  // InputError for bad options.
  FloorMarkFinder(const RobotParams& params, const FloorMarkOptions& options = {});

  // Tests the boundaries both heads agreed on (`check`'s kAgreed columns).
  // Edge maps of the parameters' size (InputError otherwise).
  FloorMarks Find(const HeadAgreement& check, const FloorMarkEdges& down, const FloorMarkEdges& up) const;

  const FloorMarkOptions& options() const { return options_; }

 private:
  struct View {
    const HeadRays* rays;
    const Eigen::Isometry3d* robot_to_camera;
    const FloorMarkEdges* edges;
  };
  bool FloorAbove(const View& own, const View& other, int u, double row_px, int min_gap_px) const;
  std::vector<char> Vote(const std::vector<double>& rows_px, const std::vector<char>& passed) const;

  int width_;
  int height_;
  FloorMarkOptions options_;
  HeadRays down_;
  HeadRays up_;
  Eigen::Isometry3d down_robot_to_camera_;  // camera_to_robot().inverse() of each
  Eigen::Isometry3d up_robot_to_camera_;
};

// Removes the floor marks' boundaries from `check` (rows NaN, verdict kFloorMark).
void RemoveFloorMarks(const FloorMarks& marks, HeadAgreement& check);

}  // namespace rovio
