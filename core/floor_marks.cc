#include "core/floor_marks.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>

#include "core/error.h"

namespace rovio {
namespace {

void ValidateOptions(const FloorMarkOptions& o) {
  const auto fail = [](const std::string& field, const std::string& problem) {
    throw InputError("", "floor_marks." + field, problem);
  };
  if (o.down_min_gap_px < 1 || o.up_min_gap_px < 1) fail("down_min_gap_px", "gaps must be at least 1 row");
  if (o.max_gap_px < std::max(o.down_min_gap_px, o.up_min_gap_px)) fail("max_gap_px", "must not be below the gaps");
  if (!(o.row_tolerance_px > 0.0 && o.row_tolerance_px <= 10.0)) fail("row_tolerance_px", "must be in (0, 10]");
  if (o.window_px < 0 || o.window_px > 100) fail("window_px", "must be in [0, 100]");
  if (!(o.min_fraction > 0.0 && o.min_fraction <= 1.0)) fail("min_fraction", "must be in (0, 1]");
  if (o.min_votes < 1) fail("min_votes", "must be at least 1");
}

void ValidateEdges(const FloorMarkEdges& e, int width, int height, const std::string& field) {
  const bool ok = e.edges && e.gradients && e.edges->type() == CV_8UC1 && e.edges->cols == width &&
                  e.edges->rows == height && e.gradients->dx.type() == CV_16SC1 &&
                  e.gradients->dy.type() == CV_16SC1 && e.gradients->dx.size() == e.edges->size() &&
                  e.gradients->dy.size() == e.edges->size();
  if (!ok) {
    throw InputError("", field,
                     "floor marks need an 8-bit edge map and 16-bit derivatives of " + std::to_string(width) + "x" +
                         std::to_string(height));
  }
}

// An edge pixel whose gradient is at least as vertical as it is horizontal.
bool HorizontalEdgeAt(const FloorMarkEdges& e, int v, int u) {
  if (e.edges->at<uchar>(v, u) == 0) return false;
  return std::abs(e.gradients->dy.at<short>(v, u)) >= std::abs(e.gradients->dx.at<short>(v, u));
}

}  // namespace

int FloorMarks::Count() const {
  return static_cast<int>(std::count(down.begin(), down.end(), 1) + std::count(up.begin(), up.end(), 1));
}

FloorMarkFinder::FloorMarkFinder(const RobotParams& params, const FloorMarkOptions& options)
    : width_(params.width),
      height_(params.height),
      options_(options),
      down_(params, Head::kDown),
      up_(params, Head::kUp),
      down_robot_to_camera_(down_.camera_to_robot().inverse()),
      up_robot_to_camera_(up_.camera_to_robot().inverse()) {
  ValidateOptions(options);
}

// Whether the first horizontal edge at least `min_gap_px` rows above (u,
// row_px) in `own`, read as a floor point, lands on an edge of the same dy
// sign in `other`.
bool FloorMarkFinder::FloorAbove(const View& own, const View& other, int u, double row_px, int min_gap_px) const {
  const int start = static_cast<int>(std::lround(row_px));
  const Eigen::Isometry3d& robot_to_other = *other.robot_to_camera;
  const double tolerance = options_.row_tolerance_px;
  const int reach = static_cast<int>(std::ceil(tolerance));
  for (int v = start - min_gap_px; v >= std::max(0, start - options_.max_gap_px); --v) {
    if (!HorizontalEdgeAt(*own.edges, v, u)) continue;
    const bool dark_above = own.edges->gradients->dy.at<short>(v, u) > 0;
    const Eigen::Vector3d ray = own.rays->RayRobot(u, v);
    if (!(ray.z() < -1e-3)) return false;  // at or above the horizon: no floor reading
    const std::optional<Eigen::Vector2d> seen = FloorPointInOther(*own.rays, ray, *other.rays, robot_to_other);
    if (!seen) return false;
    const Eigen::Vector2d& at = *seen;
    const int column = static_cast<int>(std::lround(at.x())), row = static_cast<int>(std::lround(at.y()));
    for (int r = row - reach; r <= row + reach; ++r) {
      if (r < 0 || r >= height_ || std::abs(r - at.y()) > tolerance) continue;
      for (int c = std::max(0, column - 1); c <= std::min(width_ - 1, column + 1); ++c) {
        if (HorizontalEdgeAt(*other.edges, r, c) && (other.edges->gradients->dy.at<short>(r, c) > 0) == dark_above) {
          return true;
        }
      }
    }
    return false;  // only the first edge counts: what lies right above the boundary
  }
  return false;
}

std::vector<char> FloorMarkFinder::Vote(const std::vector<double>& rows_px, const std::vector<char>& passed) const {
  std::vector<char> marks(rows_px.size(), 0);
  const int width = static_cast<int>(rows_px.size()), w = options_.window_px;
  for (int u = 0; u < width; ++u) {
    if (!std::isfinite(rows_px[u])) continue;
    int votes = 0, yes = 0;
    for (int c = std::max(0, u - w); c <= std::min(width - 1, u + w); ++c) {
      if (!std::isfinite(rows_px[c]) || std::abs(rows_px[c] - rows_px[u]) > 3.0 + 0.15 * std::abs(c - u)) continue;
      ++votes;
      yes += passed[c];
    }
    marks[u] = votes >= options_.min_votes && yes >= options_.min_fraction * votes;
  }
  return marks;
}

FloorMarks FloorMarkFinder::Find(const HeadAgreement& check, const FloorMarkEdges& down, const FloorMarkEdges& up) const {
  FloorMarks out;
  out.down.assign(width_, 0);
  out.up.assign(width_, 0);
  if (!options_.enabled) return out;
  ValidateEdges(down, width_, height_, "down_edges");
  ValidateEdges(up, width_, height_, "up_edges");
  CheckColumnCount(check.down.rows_px, width_, "down_rows_px");
  CheckColumnCount(check.up.rows_px, width_, "up_rows_px");
  const View down_view{&down_, &down_robot_to_camera_, &down}, up_view{&up_, &up_robot_to_camera_, &up};
  // A column passes when both readings hold: its own head's and the other
  // head's at the column its boundary projects to.
  const auto passes = [&](const HeadCheck& own, const HeadCheck& other, const View& own_view, const View& other_view,
                          int own_gap, int other_gap) {
    std::vector<char> passed(width_, 0);
    for (int u = 0; u < width_; ++u) {
      if (own.verdicts[u] != HeadVerdict::kAgreed || !std::isfinite(own.rows_px[u])) continue;
      const int c = own.other_columns[u];
      if (c < 0 || c >= width_ || !std::isfinite(other.rows_px[c])) continue;
      passed[u] = FloorAbove(own_view, other_view, u, own.rows_px[u], own_gap) &&
                  FloorAbove(other_view, own_view, c, other.rows_px[c], other_gap);
    }
    return passed;
  };
  const int gd = options_.down_min_gap_px, gu = options_.up_min_gap_px;
  out.down = Vote(check.down.rows_px, passes(check.down, check.up, down_view, up_view, gd, gu));
  out.up = Vote(check.up.rows_px, passes(check.up, check.down, up_view, down_view, gu, gd));
  return out;
}

void RemoveFloorMarks(const FloorMarks& marks, HeadAgreement& check) {
  const auto remove = [](const std::vector<char>& mark, HeadCheck& head) {
    for (size_t u = 0; u < mark.size() && u < head.rows_px.size(); ++u) {
      if (!mark[u]) continue;
      head.rows_px[u] = std::numeric_limits<double>::quiet_NaN();
      head.verdicts[u] = HeadVerdict::kFloorMark;
    }
  };
  remove(marks.down, check.down);
  remove(marks.up, check.up);
}

}  // namespace rovio
