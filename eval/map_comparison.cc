#include "eval/map_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "core/error.h"

namespace rovio {
namespace {

using Eigen::Vector2d;
using Polygon = std::vector<Vector2d>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEpsM = 1e-9;  // geometric tolerance: far below any cell

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// ---------------------------------------------------------------- reading ---

Polygon ReadFootprint(const JsonFields& obstacle) {
  const Json& raw = obstacle.Raw("footprint");
  if (!raw.is_array()) obstacle.Fail("footprint", "expected an array of [x, y] points");
  if (raw.size() < 3) obstacle.Fail("footprint", "needs at least 3 points");
  Polygon polygon;
  for (size_t i = 0; i < raw.size(); ++i) {
    const Json& q = raw[i];
    const bool ok = q.is_array() && q.size() == 2 && q[0].is_number() && q[1].is_number() &&
                    std::isfinite(q[0].get<double>()) && std::isfinite(q[1].get<double>());
    if (!ok) obstacle.Fail("footprint[" + std::to_string(i) + "]", "expected [x, y] with finite numbers");
    polygon.emplace_back(q[0].get<double>(), q[1].get<double>());
  }
  double twice_area = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) twice_area += Cross(polygon[i], polygon[(i + 1) % polygon.size()]);
  if (std::abs(twice_area) < 1e-12) obstacle.Fail("footprint", "has no area");
  return polygon;
}

// --------------------------------------------------------------- geometry ---

double PointSegmentDistance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len_sq = ab.squaredNorm();
  const double t = len_sq > 0.0 ? std::clamp((p - a).dot(ab) / len_sq, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double DistanceToBoundary(const Vector2d& p, const Polygon& polygon) {
  double best = kInf;
  for (size_t i = 0; i < polygon.size(); ++i) {
    best = std::min(best, PointSegmentDistance(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  }
  return best;
}

// Crossing-number test; points on the boundary may go either way.
bool InsideByCrossings(const Vector2d& p, const Polygon& polygon) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Vector2d& a = polygon[i];
    const Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

bool StrictlyInside(const Vector2d& p, const Polygon& polygon) {
  return InsideByCrossings(p, polygon) && DistanceToBoundary(p, polygon) > kEpsM;
}

// 0 inside (or on) the polygon, else the distance to its boundary.
double DistanceToPolygon(const Vector2d& p, const Polygon& polygon) {
  const double d = DistanceToBoundary(p, polygon);
  return InsideByCrossings(p, polygon) ? 0.0 : d;
}

struct Box {
  Vector2d lo = Vector2d::Constant(kInf), hi = Vector2d::Constant(-kInf);
  void Extend(const Vector2d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
  bool Overlaps(const Box& o) const {
    return lo.x() <= o.hi.x() + kEpsM && o.lo.x() <= hi.x() + kEpsM && lo.y() <= o.hi.y() + kEpsM &&
           o.lo.y() <= hi.y() + kEpsM;
  }
};

// Whether segment a-b passes through the polygon's interior. Exact for simple
// polygons: split the segment at every point where it meets the boundary;
// each piece then lies wholly inside, outside or on the boundary, so testing
// its midpoint decides. Grazing a corner or running along an edge is not
// passing through.
bool PassesThroughInterior(const Vector2d& a, const Vector2d& b, const Polygon& polygon) {
  const Vector2d d = b - a;
  std::vector<double> cuts = {0.0, 1.0};
  const double d_len = d.norm();
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vector2d& c = polygon[i];
    const Vector2d e = polygon[(i + 1) % polygon.size()] - c;
    const double denom = Cross(d, e);
    if (std::abs(denom) > 1e-12 * d_len * e.norm()) {
      const double t = Cross(c - a, e) / denom, u = Cross(c - a, d) / denom;
      if (t >= 0.0 && t <= 1.0 && u >= -1e-9 && u <= 1.0 + 1e-9) cuts.push_back(t);
    } else if (d_len > 0.0) {
      // Parallel: cutting at the edge's ends is enough (extra cuts never hurt).
      for (const Vector2d& q : {c, Vector2d(c + e)}) cuts.push_back(std::clamp((q - a).dot(d) / (d_len * d_len), 0.0, 1.0));
    }
  }
  std::sort(cuts.begin(), cuts.end());
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    if ((cuts[i + 1] - cuts[i]) * d_len <= kEpsM) continue;
    if (StrictlyInside(a + 0.5 * (cuts[i] + cuts[i + 1]) * d, polygon)) return true;
  }
  return false;
}

// ------------------------------------------------------ nearest neighbours ---

// Points hashed into square buckets; the nearest one is found ring by ring.
class PointGrid {
 public:
  PointGrid(const std::vector<Vector2d>& points, double bucket_m) : points_(points), bucket_m_(bucket_m) {
    for (size_t i = 0; i < points.size(); ++i) {
      const auto [ix, iy] = BucketOf(points[i]);
      buckets_[Key(ix, iy)].push_back(static_cast<int>(i));
      lo_x_ = std::min(lo_x_, ix), hi_x_ = std::max(hi_x_, ix);
      lo_y_ = std::min(lo_y_, iy), hi_y_ = std::max(hi_y_, iy);
    }
  }

  // Index of the nearest point within `max_m` (inclusive), -1 when none.
  int Nearest(const Vector2d& p, double max_m = kInf) const {
    if (points_.empty()) return -1;
    const auto [qx, qy] = BucketOf(p);
    const int64_t last_ring = std::max({std::abs(qx - lo_x_), std::abs(qx - hi_x_), std::abs(qy - lo_y_),
                                        std::abs(qy - hi_y_)});
    int best = -1;
    double best_d = kInf;
    for (int64_t r = 0; r <= last_ring; ++r) {
      // Every point in ring r is at least (r - 1) buckets away.
      const double ring_min_m = (r - 1) * bucket_m_;
      if (ring_min_m > std::min(best_d, max_m)) break;
      for (int64_t ix = qx - r; ix <= qx + r; ++ix) {
        const bool edge_column = ix == qx - r || ix == qx + r;
        for (int64_t iy = qy - r; iy <= qy + r; iy += edge_column ? 1 : 2 * std::max<int64_t>(r, 1)) {
          const auto it = buckets_.find(Key(ix, iy));
          if (it == buckets_.end()) continue;
          for (int i : it->second) {
            const double d = (points_[i] - p).norm();
            if (d < best_d || (d == best_d && i < best)) best_d = d, best = i;
          }
        }
      }
    }
    return best_d <= max_m ? best : -1;
  }

 private:
  std::pair<int64_t, int64_t> BucketOf(const Vector2d& p) const {
    return {static_cast<int64_t>(std::floor(p.x() / bucket_m_)), static_cast<int64_t>(std::floor(p.y() / bucket_m_))};
  }
  static int64_t Key(int64_t ix, int64_t iy) { return (ix << 32) ^ (iy & 0xffffffffLL); }

  const std::vector<Vector2d>& points_;
  double bucket_m_;
  std::unordered_map<int64_t, std::vector<int>> buckets_;
  int64_t lo_x_ = std::numeric_limits<int64_t>::max(), hi_x_ = std::numeric_limits<int64_t>::min();
  int64_t lo_y_ = std::numeric_limits<int64_t>::max(), hi_y_ = std::numeric_limits<int64_t>::min();
};

// -------------------------------------------------------------- comparison ---

struct TruthSample {
  Vector2d xy;
  int footprint = 0;
  int vertex = -1;  // the footprint's vertex this sample is, or -1 on an edge
};

// Every edge sampled every `step_m` or closer, from its first vertex on.
std::vector<TruthSample> SampleBoundaries(const FloorPlanTruth& truth, double step_m) {
  std::vector<TruthSample> samples;
  for (size_t f = 0; f < truth.footprints.size(); ++f) {
    const Polygon& polygon = truth.footprints[f].polygon;
    for (size_t i = 0; i < polygon.size(); ++i) {
      const Vector2d& a = polygon[i];
      const Vector2d& b = polygon[(i + 1) % polygon.size()];
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m - 1e-9)));
      for (int k = 0; k < pieces; ++k) {
        samples.push_back({a + (b - a) * (static_cast<double>(k) / pieces), static_cast<int>(f),
                           k == 0 ? static_cast<int>(i) : -1});
      }
    }
  }
  return samples;
}

// A sample is visible from a station within range when the straight line to
// it crosses no footprint's interior. The last `near_m` before the sample are
// not tested: the sample sits on its own footprint's boundary (or on a
// touching one), where rounding must not hide it.
bool VisibleFrom(const Vector2d& station, const Vector2d& sample, const FloorPlanTruth& truth,
                 const std::vector<Box>& boxes, double max_range_m, double near_m) {
  const Vector2d d = sample - station;
  const double length = d.norm();
  if (length > max_range_m) return false;
  if (length <= kEpsM) return true;
  const Vector2d end = sample - d / length * std::min(near_m, 0.5 * length);
  Box segment;
  segment.Extend(station);
  segment.Extend(end);
  for (size_t f = 0; f < truth.footprints.size(); ++f) {
    if (boxes[f].Overlaps(segment) && PassesThroughInterior(station, end, truth.footprints[f].polygon)) return false;
  }
  return true;
}

std::vector<Box> FootprintBoxes(const FloorPlanTruth& truth) {
  std::vector<Box> boxes(truth.footprints.size());
  for (size_t f = 0; f < truth.footprints.size(); ++f) {
    for (const Vector2d& q : truth.footprints[f].polygon) boxes[f].Extend(q);
  }
  return boxes;
}

// Obstacles mapped: of the footprints that are not walls and come within
// `near_m` of a station, how many have an occupied cell within `match_m`
// (0 inside). Sets the counts and the fraction of `result`.
void CountObstaclesMapped(const std::vector<Vector2d>& occupied, const std::vector<Vector2d>& stations,
                          const FloorPlanTruth& truth, double near_m, double match_m, MapComparison& result) {
  for (const FloorPlanTruth::Footprint& footprint : truth.footprints) {
    if (footprint.label == "wall") continue;
    const bool near = std::any_of(stations.begin(), stations.end(), [&](const Vector2d& s) {
      return DistanceToBoundary(s, footprint.polygon) <= near_m;
    });
    if (!near) continue;
    ++result.obstacles_near;
    Box reach;
    for (const Vector2d& q : footprint.polygon) reach.Extend(q);
    reach.lo.array() -= match_m, reach.hi.array() += match_m;
    const bool mapped = std::any_of(occupied.begin(), occupied.end(), [&](const Vector2d& p) {
      Box cell;
      cell.Extend(p);
      return reach.Overlaps(cell) && DistanceToPolygon(p, footprint.polygon) <= match_m;
    });
    result.obstacles_mapped += mapped;
  }
  if (result.obstacles_near > 0) {
    result.obstacles_mapped_fraction = static_cast<double>(result.obstacles_mapped) / result.obstacles_near;
  }
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / values.size();
}

double FractionWithin(const std::vector<double>& distances, double threshold_m) {
  if (distances.empty()) return kNaN;
  const auto n = std::count_if(distances.begin(), distances.end(), [&](double d) { return d <= threshold_m; });
  return static_cast<double>(n) / distances.size();
}

// F1 = 2 P R / (P + R): 0 when both are 0, NaN when either is undefined.
double F1(double precision, double recall) {
  if (!std::isfinite(precision) || !std::isfinite(recall)) return kNaN;
  return precision + recall > 0.0 ? 2.0 * precision * recall / (precision + recall) : 0.0;
}

std::string FormatNumber(double value, const char* format) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// Two decimals at least ("0.05", "0.10"), more when the value needs them.
std::string ThresholdKey(double threshold_m) {
  for (int decimals = 2; decimals < 9; ++decimals) {
    const std::string text = FormatNumber(threshold_m, ("%." + std::to_string(decimals) + "f").c_str());
    if (std::abs(std::stod(text) - threshold_m) < 1e-12) return text;
  }
  return FormatNumber(threshold_m, "%.9g");
}

Json XyOrNull(const std::optional<Vector2d>& xy) {
  return xy ? Json::array({xy->x(), xy->y()}) : Json(nullptr);
}

}  // namespace

FloorPlanTruth FloorPlanFromSceneTruth(const Json& scene_truth, const std::string& file) {
  FloorPlanTruth truth;
  if (scene_truth.is_null()) return truth;
  const JsonFields top(scene_truth, file, "scene_truth");
  if (top.Has("obstacles")) {
    for (const JsonFields& obstacle : top.ObjectArray("obstacles")) {
      const std::string label = obstacle.String("label");
      Polygon polygon = ReadFootprint(obstacle);  // checked even when it stays off the floor
      if (obstacle.BoolOr("touches_floor", true)) truth.footprints.push_back({label, std::move(polygon)});
    }
  }
  if (top.Has("landmarks")) {
    for (const JsonFields& landmark : top.ObjectArray("landmarks")) {
      truth.landmarks.push_back({landmark.String("label"), Vector2d(landmark.Number("x_m"), landmark.Number("y_m"))});
    }
  }
  return truth;
}

double DistanceToFloorPlanM(const Eigen::Vector2d& p, const FloorPlanTruth& truth) {
  double best = kInf;
  for (const FloorPlanTruth::Footprint& footprint : truth.footprints) {
    best = std::min(best, DistanceToPolygon(p, footprint.polygon));
  }
  return best;
}

std::vector<bool> VisibleTruthPoints(const std::vector<Eigen::Vector2d>& points,
                                     const std::vector<Eigen::Vector2d>& stations, const FloorPlanTruth& truth,
                                     double max_range_m, double near_m) {
  const std::vector<Box> boxes = FootprintBoxes(truth);
  std::vector<bool> visible(points.size(), false);
  for (size_t i = 0; i < points.size(); ++i) {
    for (const Vector2d& station : stations) {
      if (VisibleFrom(station, points[i], truth, boxes, max_range_m, near_m)) {
        visible[i] = true;
        break;
      }
    }
  }
  return visible;
}

FalseFreeCells MeasureFalseFree(const FreeSpace& free, double cell_m, const FloorPlanTruth& truth) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("MeasureFalseFree: cell_m must be positive");
  FalseFreeCells out;
  out.free_cells = static_cast<int>(free.centres.size());
  if (truth.footprints.empty()) {
    out.reason = "no true footprints (landmarks only)";
    return out;
  }
  if (free.centres.empty()) {
    out.reason = "the map has no free cell";
    return out;
  }
  if (free.viewpoints.empty()) {
    out.reason = "no viewpoint the free cells were seen from";
    return out;
  }
  const std::vector<Box> boxes = FootprintBoxes(truth);
  // Neighbouring cells are mostly seen from the same viewpoint: try the last
  // one that saw a cell first (the answer does not depend on the order).
  size_t last_seen_from = 0;
  const auto seen = [&](const Vector2d& centre) {
    for (size_t k = 0; k < free.viewpoints.size(); ++k) {
      const size_t v = (last_seen_from + k) % free.viewpoints.size();
      if (VisibleFrom(free.viewpoints[v], centre, truth, boxes, kInf, cell_m)) {
        last_seen_from = v;
        return true;
      }
    }
    return false;
  };
  for (const Vector2d& centre : free.centres) {
    if (seen(centre)) continue;
    ++out.false_free_cells;
    ++(DistanceToFloorPlanM(centre, truth) == 0.0 ? out.inside_footprint : out.behind_footprint);
    out.centres.push_back(centre);
  }
  out.fraction = static_cast<double>(out.false_free_cells) / out.free_cells;
  return out;
}

// A vertex where the outline turns by at least 30 degrees: a corner a person
// would measure (Table I), not one of the many vertices of a round outline.
bool IsCorner(const std::vector<Vector2d>& polygon, int vertex) {
  const int n = static_cast<int>(polygon.size());
  const Vector2d in = polygon[vertex] - polygon[(vertex + n - 1) % n];
  const Vector2d out = polygon[(vertex + 1) % n] - polygon[vertex];
  if (in.norm() == 0.0 || out.norm() == 0.0) return false;
  const double turn = std::atan2(std::abs(in.x() * out.y() - in.y() * out.x()), in.dot(out));
  return turn >= 30.0 * M_PI / 180.0;
}

MapComparison CompareMap(const std::vector<Eigen::Vector2d>& occupied_centres, double cell_m,
                         const std::vector<Eigen::Vector2d>& stations, const FloorPlanTruth& truth,
                         const MapComparisonOptions& options) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("CompareMap: cell_m must be positive");
  MapComparison result;
  result.occupied_cells = static_cast<int>(occupied_centres.size());
  result.unknown_policy = "unknown cells count as not occupied; true boundary points hidden from every station or "
                          "beyond " + FormatNumber(options.max_range_m, "%g") + " m are not counted";

  // Accuracy: occupied cells to the truth.
  std::vector<double> to_truth;
  if (!truth.footprints.empty()) {
    for (const Vector2d& p : occupied_centres) to_truth.push_back(DistanceToFloorPlanM(p, truth));
  }

  // Completeness: visible true boundary samples to the nearest occupied cell.
  const std::vector<TruthSample> samples = SampleBoundaries(truth, 0.5 * cell_m);
  std::vector<Vector2d> sample_xy;
  for (const TruthSample& s : samples) sample_xy.push_back(s.xy);
  const std::vector<bool> visible = VisibleTruthPoints(sample_xy, stations, truth, options.max_range_m, 0.5 * cell_m);
  const PointGrid grid(occupied_centres, 2.0 * cell_m);
  std::vector<double> to_occupied;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!visible[i]) continue;
    ++result.truth_points;
    const int nearest = grid.Nearest(samples[i].xy);
    to_occupied.push_back(nearest >= 0 ? (occupied_centres[nearest] - samples[i].xy).norm() : kInf);
  }
  result.accuracy_m = Mean(to_truth);
  // Without a single occupied cell nothing is near the truth: undefined, not infinite.
  if (!occupied_centres.empty()) result.completeness_m = Mean(to_occupied);
  result.chamfer_m = 0.5 * (result.accuracy_m + result.completeness_m);
  result.occupied_to_truth = ComputeErrorStats(to_truth);
  result.truth_to_occupied = ComputeErrorStats(to_occupied);
  for (double t : options.thresholds_m) {
    PrecisionRecall pr;
    pr.threshold_m = t;
    pr.precision = FractionWithin(to_truth, t);
    pr.recall = FractionWithin(to_occupied, t);
    pr.f1 = F1(pr.precision, pr.recall);
    result.f1.push_back(pr);
  }

  // Table I: every landmark, and the corners of footprints a station sees.
  std::vector<TableIRow> rows;
  const auto add_row = [&rows](const std::string& label, const Vector2d& xy) {
    TableIRow row;
    row.label = label;
    row.true_xy = xy;
    rows.push_back(row);
  };
  for (const FloorPlanTruth::Landmark& landmark : truth.landmarks) add_row(landmark.label, landmark.xy);
  for (size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].vertex < 0 || !visible[i]) continue;
    if (!IsCorner(truth.footprints[samples[i].footprint].polygon, samples[i].vertex)) continue;
    add_row(truth.footprints[samples[i].footprint].label + " corner " + std::to_string(samples[i].vertex),
            samples[i].xy);
  }
  std::vector<double> table_errors;
  for (TableIRow& row : rows) {
    const int nearest = grid.Nearest(row.true_xy, options.table_match_radius_m);
    if (nearest < 0) {
      ++result.table_i_not_mapped;
      continue;
    }
    row.mapped_xy = occupied_centres[nearest];
    row.error_m = (*row.mapped_xy - row.true_xy).norm();
    table_errors.push_back(row.error_m);
  }
  result.table_i = std::move(rows);
  result.table_i_mean_error_m = Mean(table_errors);
  CountObstaclesMapped(occupied_centres, stations, truth, options.obstacle_near_m, options.obstacle_match_m, result);
  return result;
}

MapComparison CompareMap(const std::vector<Eigen::Vector2d>& occupied_centres, const FreeSpace& free,
                         double cell_m, const std::vector<Eigen::Vector2d>& stations, const FloorPlanTruth& truth,
                         const MapComparisonOptions& options) {
  MapComparison result = CompareMap(occupied_centres, cell_m, stations, truth, options);
  result.false_free = MeasureFalseFree(free, cell_m, truth);
  return result;
}

Json MapComparisonToJson(const MapComparison& comparison) {
  Json f1 = Json::object();
  for (const PrecisionRecall& pr : comparison.f1) {
    f1[ThresholdKey(pr.threshold_m)] = {{"precision", NumberOrNull(pr.precision)},
                                        {"recall", NumberOrNull(pr.recall)},
                                        {"f1", NumberOrNull(pr.f1)}};
  }
  Json table = Json::array();
  for (const TableIRow& row : comparison.table_i) {
    table.push_back({{"label", row.label},
                     {"mapped_xy_m", XyOrNull(row.mapped_xy)},
                     {"true_xy_m", XyOrNull(row.true_xy)},
                     {"error_m", NumberOrNull(row.error_m)}});
  }
  Json j = {{"accuracy_m", NumberOrNull(comparison.accuracy_m)},
            {"completeness_m", NumberOrNull(comparison.completeness_m)},
            {"chamfer_m", NumberOrNull(comparison.chamfer_m)},
            {"occupied_cells", comparison.occupied_cells},
            {"truth_points", comparison.truth_points},
            {"f1", f1},
            {"table_i", table},
            {"table_i_mean_error_m", NumberOrNull(comparison.table_i_mean_error_m)},
            {"table_i_not_mapped", comparison.table_i_not_mapped},
            {"obstacles_near", comparison.obstacles_near},
            {"obstacles_mapped", comparison.obstacles_mapped},
            {"obstacles_mapped_fraction", NumberOrNull(comparison.obstacles_mapped_fraction)},
            {"unknown_policy", comparison.unknown_policy}};
  Json reasons = Json::object();
  if (comparison.obstacles_near == 0) {
    reasons["obstacles_mapped_fraction"] = "no true obstacle (other than a wall) near a station";
  }
  if (const std::optional<FalseFreeCells>& ff = comparison.false_free) {
    j["free_cells"] = ff->free_cells;
    j["false_free_cells"] = ff->false_free_cells;
    j["false_free_inside_cells"] = ff->inside_footprint;
    j["false_free_behind_cells"] = ff->behind_footprint;
    j["false_free_fraction"] = NumberOrNull(ff->fraction);
    if (!ff->reason.empty()) reasons["false_free_fraction"] = ff->reason;
  }
  if (!reasons.empty()) j["reasons"] = reasons;
  return j;
}

}  // namespace rovio
