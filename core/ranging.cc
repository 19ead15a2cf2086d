#include "core/ranging.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/error.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Row step of the central differences of the stereo range: the triangulation
// is smooth on the scale of a pixel and the undistortion solved to 1e-12 px, so
// the difference quotient is good to ~1e-9 relative.
constexpr double kRowStepPx = 0.01;
// Step in normalised coordinates for the lens distortion's Jacobian
// (closed form, so round-off is ~1e-10 relative).
constexpr double kNormalizedStep = 1e-6;

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// d/dv of FloorRangeOfRay for a ray r whose derivative along the row is dr:
// range = h * a / b with a = |r_xy|, b = -r_z.
double FloorRangeSlope(const Eigen::Vector3d& r, const Eigen::Vector3d& dr, double height_m) {
  const double a = std::hypot(r.x(), r.y()), b = -r.z();
  if (!(b > 0.0) || !(a > 0.0)) return kNaN;
  const double da = (r.x() * dr.x() + r.y() * dr.y()) / a, db = -dr.z();
  return height_m * (da * b - a * db) / (b * b);
}

// Row value at fractional column u, linear between the two neighbouring columns.
double InterpolateRow(const std::vector<double>& rows, double u) {
  if (rows.empty() || !(u >= 0.0) || u > static_cast<double>(rows.size() - 1)) return kNaN;
  const size_t i = static_cast<size_t>(std::floor(u));
  const double f = u - static_cast<double>(i);
  if (f == 0.0 || i + 1 >= rows.size()) return rows[i];
  return (1.0 - f) * rows[i] + f * rows[i + 1];  // NaN if either neighbour is
}

StereoPoint NoPoint() { return StereoPoint{}; }

}  // namespace

const char* RangingMethodName(RangingMethod method) {
  switch (method) {
    case RangingMethod::kFlatFloorDown:
      return "flat_floor_down";
    case RangingMethod::kFlatFloorUp:
      return "flat_floor_up";
    case RangingMethod::kStereoGeometric:
      return "stereo_geometric";
    case RangingMethod::kGroundDown:
      return "ground_down";
    case RangingMethod::kGroundUp:
      return "ground_up";
    case RangingMethod::kStereoCurve:
      return "stereo";
  }
  return "?";
}

RangingMethod ParseRangingMethod(const std::string& name, const std::string& file, const std::string& field) {
  std::string expected;
  for (RangingMethod method : kRangingMethods) {
    if (name == RangingMethodName(method)) return method;
    expected += (expected.empty() ? "" : "|") + std::string(RangingMethodName(method));
  }
  throw InputError(file, field, "unknown value \"" + name + "\" (expected " + expected + ")");
}

// ---------------------------------------------------------------------------
// Flat floor.

double FloorRangeOfRay(const Eigen::Vector3d& ray_robot, double height_m) {
  if (!(ray_robot.z() < 0.0)) return kNaN;
  return height_m * std::hypot(ray_robot.x(), ray_robot.y()) / -ray_robot.z();
}

FlatFloorRanging::FlatFloorRanging(const RobotParams& params, Head head) : rays_(params, head) {}

double FlatFloorRanging::RangeM(double u, double v) const {
  if (!std::isfinite(u) || !std::isfinite(v)) return kNaN;
  return FloorRangeOfRay(rays_.RayRobot(u, v), rays_.centre_robot().z());
}

double FlatFloorRanging::RangeSlopeMPerPx(double u, double v) const {
  if (!std::isfinite(u) || !std::isfinite(v)) return kNaN;
  const Eigen::Vector2d n = rays_.camera().Undistort(Eigen::Vector2d(u, v));
  return FloorRangeSlope(RayOf(n), RayRowDerivative(n), rays_.centre_robot().z());
}

Eigen::Vector3d FlatFloorRanging::RayOf(const Eigen::Vector2d& normalized) const {
  return rays_.camera_to_robot().linear() * Eigen::Vector3d(normalized.x(), normalized.y(), 1.0);
}

Eigen::Vector3d FlatFloorRanging::RayRowDerivative(const Eigen::Vector2d& normalized) const {
  // d(normalized)/dv = J^-1 (0, 1/fy), J the Jacobian of the (closed-form) lens
  // distortion, by central differences: cheaper than undistorting twice more.
  const CameraModel& camera = rays_.camera();
  const double h = kNormalizedStep;
  Eigen::Matrix2d jacobian;
  jacobian.col(0) = (camera.Distort(normalized + Eigen::Vector2d(h, 0)) - camera.Distort(normalized - Eigen::Vector2d(h, 0))) / (2 * h);
  jacobian.col(1) = (camera.Distort(normalized + Eigen::Vector2d(0, h)) - camera.Distort(normalized - Eigen::Vector2d(0, h))) / (2 * h);
  const Eigen::Vector2d dn = jacobian.inverse() * Eigen::Vector2d(0.0, 1.0 / camera.intrinsics().fy);
  return rays_.camera_to_robot().linear() * Eigen::Vector3d(dn.x(), dn.y(), 0.0);
}

void FlatFloorRanging::ColumnRangesAndSlopes(const std::vector<double>& rows_px, std::vector<double>* ranges_m,
                                             std::vector<double>* slopes_m_per_px,
                                             std::vector<double>* bearings_rad) const {
  CheckColumnCount(rows_px, rays_.camera().width(), "rows_px");
  for (std::vector<double>* out : {ranges_m, slopes_m_per_px, bearings_rad}) {
    if (out) out->assign(rows_px.size(), kNaN);
  }
  std::vector<size_t> columns;
  std::vector<cv::Point2d> pixels;
  for (size_t u = 0; u < rows_px.size(); ++u) {
    if (!std::isfinite(rows_px[u])) continue;
    columns.push_back(u);
    pixels.emplace_back(static_cast<double>(u), rows_px[u]);
  }
  const std::vector<cv::Point2d> normalized = rays_.camera().UndistortMany(pixels);
  const double height = rays_.centre_robot().z();
  for (size_t i = 0; i < columns.size(); ++i) {
    const Eigen::Vector2d n(normalized[i].x, normalized[i].y);
    const Eigen::Vector3d r = RayOf(n);
    if (ranges_m) (*ranges_m)[columns[i]] = FloorRangeOfRay(r, height);
    if (slopes_m_per_px) (*slopes_m_per_px)[columns[i]] = FloorRangeSlope(r, RayRowDerivative(n), height);
    if (bearings_rad) (*bearings_rad)[columns[i]] = std::atan2(r.y(), r.x());
  }
}

std::vector<double> FlatFloorRanging::ColumnRangesM(const std::vector<double>& rows_px) const {
  std::vector<double> ranges;
  ColumnRangesAndSlopes(rows_px, &ranges, nullptr);
  return ranges;
}

std::vector<double> FlatFloorRanging::ColumnSlopesMPerPx(const std::vector<double>& rows_px) const {
  std::vector<double> slopes;
  ColumnRangesAndSlopes(rows_px, nullptr, &slopes);
  return slopes;
}

// ---------------------------------------------------------------------------
// Stereo.

StereoRanging::StereoRanging(const RobotParams& params) : down_(params, Head::kDown), up_(params, Head::kUp) {}

StereoPoint StereoRanging::TriangulateRays(const Eigen::Vector3d& ray_down, const Eigen::Vector3d& ray_up) const {
  const double a_down = ray_down.head<2>().norm(), a_up = ray_up.head<2>().norm();
  if (!(a_down > 0.0) || !(a_up > 0.0)) return NoPoint();
  const Eigen::Vector2d e_down = ray_down.head<2>() / a_down, e_up = ray_up.head<2>() / a_up;
  const double k_down = -ray_down.z() / a_down, k_up = -ray_up.z() / a_up;
  const Eigen::Vector3d c_down = down_.centre_robot(), c_up = up_.centre_robot();
  // Only the baseline's component along the bearing counts: the point is taken
  // in the vertical plane of the down ray (the paper ignores the sideways shift).
  const double along = (c_down - c_up).head<2>().dot(e_down);
  const double c = e_up.dot(e_down);
  if (!(c > 0.0)) return NoPoint();
  const double denominator = k_up / c - k_down;
  if (!(std::abs(denominator) > 1e-12)) return NoPoint();  // parallel rays: at infinity
  const double range = (c_up.z() - c_down.z() - k_up * along / c) / denominator;
  if (!(range > 0.0) || !((range + along) / c > 0.0)) return NoPoint();  // behind a camera
  StereoPoint point;
  point.range_m = range;
  point.height_m = c_down.z() - k_down * range;
  point.bearing_rad = std::atan2(e_down.y(), e_down.x());
  return point;
}

StereoPoint StereoRanging::Triangulate(double u_down, double v_down, double u_up, double v_up) const {
  if (!std::isfinite(u_down) || !std::isfinite(v_down) || !std::isfinite(u_up) || !std::isfinite(v_up)) {
    return NoPoint();
  }
  return TriangulateRays(down_.RayRobot(u_down, v_down), up_.RayRobot(u_up, v_up));
}

Eigen::Vector2d StereoRanging::RangeSlopesMPerPx(double u_down, double v_down, double u_up, double v_up) const {
  const auto range = [&](double vd, double vu) { return Triangulate(u_down, vd, u_up, vu).range_m; };
  const double h = kRowStepPx;
  return {(range(v_down + h, v_up) - range(v_down - h, v_up)) / (2.0 * h),
          (range(v_down, v_up + h) - range(v_down, v_up - h)) / (2.0 * h)};
}

Eigen::Vector3d StereoRanging::PointRobot(const StereoPoint& point) const {
  const Eigen::Vector2d xy = down_.centre_robot().head<2>() +
                             point.range_m * Eigen::Vector2d(std::cos(point.bearing_rad), std::sin(point.bearing_rad));
  return {xy.x(), xy.y(), point.height_m};
}

double StereoRanging::MatchSamePoint(double u, double v_down, const std::vector<double>& rows_up) const {
  const Eigen::Vector3d ray_down = down_.RayRobot(u, v_down);
  const Eigen::Isometry3d robot_to_up = up_.camera_to_robot().inverse();
  // The up column where a robot-frame point appears (NaN behind the camera).
  const auto up_column = [&](const Eigen::Vector3d& point_robot) {
    const Eigen::Vector3d p = robot_to_up * point_robot;
    return p.z() > 0.0 ? up_.camera().Project(p).x() : kNaN;
  };
  // Start from the floor point of the down ray (obstacle bases are on the floor).
  double u_up = u;
  const double floor_range = FloorRangeOfRay(ray_down, down_.centre_robot().z());
  if (std::isfinite(floor_range)) {
    const Eigen::Vector3d floor_point =
        down_.centre_robot() + ray_down * (down_.centre_robot().z() / -ray_down.z());
    const double guess = up_column(floor_point);
    if (std::isfinite(guess)) u_up = guess;
  }
  // Fixed point: the partner's column moves only through the point's distance,
  // which changes little with it, so this converges in a few steps.
  for (int iteration = 0; iteration < 8; ++iteration) {
    const double v_up = InterpolateRow(rows_up, u_up);
    if (!std::isfinite(v_up)) return kNaN;
    const StereoPoint point = TriangulateRays(ray_down, up_.RayRobot(u_up, v_up));
    if (!std::isfinite(point.range_m)) return kNaN;
    const double next = up_column(PointRobot(point));
    if (!std::isfinite(next)) return kNaN;
    const bool converged = std::abs(next - u_up) < 1e-4;
    u_up = next;
    if (converged) break;
  }
  return std::isfinite(InterpolateRow(rows_up, u_up)) ? u_up : kNaN;
}

std::vector<StereoPoint> StereoRanging::TriangulateColumns(const std::vector<double>& rows_down,
                                                           const std::vector<double>& rows_up, StereoMatch match,
                                                           std::vector<double>* up_columns) const {
  CheckColumnCount(rows_down, down_.camera().width(), "rows_down");
  CheckColumnCount(rows_up, up_.camera().width(), "rows_up");
  std::vector<StereoPoint> points(rows_down.size());
  if (up_columns) up_columns->assign(rows_down.size(), kNaN);
  for (size_t u = 0; u < rows_down.size(); ++u) {
    if (!std::isfinite(rows_down[u])) continue;
    const double x = static_cast<double>(u);
    const double u_up = match == StereoMatch::kSameColumn ? x : MatchSamePoint(x, rows_down[u], rows_up);
    const double v_up = InterpolateRow(rows_up, u_up);
    if (!std::isfinite(v_up)) continue;
    points[u] = Triangulate(x, rows_down[u], u_up, v_up);
    if (up_columns && std::isfinite(points[u].range_m)) (*up_columns)[u] = u_up;
  }
  return points;
}

// ---------------------------------------------------------------------------
// Curves and the "ranging" section.

const char* CurveModelName(CurveModel model) {
  switch (model) {
    case CurveModel::kExp1:
      return "exp1";
    case CurveModel::kExp2:
      return "exp2";
    case CurveModel::kExp2c:
      return "exp2c";
  }
  return "?";
}

const char* CurveKindName(CurveKind kind) {
  switch (kind) {
    case CurveKind::kGroundDown:
      return "ground_down";
    case CurveKind::kGroundUp:
      return "ground_up";
    case CurveKind::kStereo:
      return "stereo";
  }
  return "?";
}

RangingMethod MethodOfCurve(CurveKind kind) {
  switch (kind) {
    case CurveKind::kGroundDown:
      return RangingMethod::kGroundDown;
    case CurveKind::kGroundUp:
      return RangingMethod::kGroundUp;
    case CurveKind::kStereo:
      return RangingMethod::kStereoCurve;
  }
  return RangingMethod::kGroundDown;
}

double RangeCurve::RangeM(double x_px) const {
  if (!std::isfinite(x_px) || x_px < valid_lo_px || x_px > valid_hi_px) return kNaN;
  // Unused coefficients are zero, so one formula serves all three models.
  const double range = a * std::exp(b * x_px) + c * std::exp(d * x_px) + e;
  return std::isfinite(range) ? range : kNaN;
}

double RangeCurve::SlopeMPerPx(double x_px) const {
  if (!std::isfinite(RangeM(x_px))) return kNaN;
  const double slope = a * b * std::exp(b * x_px) + c * d * std::exp(d * x_px);
  return std::isfinite(slope) ? slope : kNaN;
}

double ErrorTable::SigmaM(double distance) const {
  const size_t n = distance_m.size();
  if (n == 0 || std::isnan(distance)) return kNaN;
  if (distance <= distance_m.front() || n == 1) return sigma_m.front();
  if (distance >= distance_m.back()) {
    // Errors grow with distance: continue the last segment rather than flatten.
    const double slope = (sigma_m[n - 1] - sigma_m[n - 2]) / (distance_m[n - 1] - distance_m[n - 2]);
    return std::max(sigma_m.back(), sigma_m.back() + slope * (distance - distance_m.back()));
  }
  const size_t hi = static_cast<size_t>(std::upper_bound(distance_m.begin(), distance_m.end(), distance) -
                                        distance_m.begin());
  const size_t lo = hi - 1;
  const double f = (distance - distance_m[lo]) / (distance_m[hi] - distance_m[lo]);
  return sigma_m[lo] + f * (sigma_m[hi] - sigma_m[lo]);
}

const RangeCurve& RangingSection::Curve(CurveKind kind, const std::string& method) const {
  const auto it = curves.find(kind);
  if (it == curves.end()) {
    throw InputError(file, std::string("ranging.curves.") + CurveKindName(kind),
                     "missing: method '" + method + "' needs it");
  }
  return it->second;
}

const ErrorTable* RangingSection::ExpectedError(RangingMethod method) const {
  const auto it = expected_error_m.find(method);
  return it == expected_error_m.end() ? nullptr : &it->second;
}

const ErrorTable* RangingSection::CovarianceError(RangingMethod method) const {
  const auto it = covariance_error_m.find(method);
  return it == covariance_error_m.end() ? nullptr : &it->second;
}

const RangingBand* RangingSection::BandAt(double distance) const {
  if (bands.empty() || std::isnan(distance)) return nullptr;
  if (distance < bands.front().from_m) return &bands.front();
  for (size_t i = 0; i < bands.size(); ++i) {
    if (distance < bands[i].to_m) {
      if (distance >= bands[i].from_m) return &bands[i];
      // In the gap before band i: the nearer of it and the one before.
      return distance - bands[i - 1].to_m <= bands[i].from_m - distance ? &bands[i - 1] : &bands[i];
    }
  }
  return &bands.back();
}

std::map<RangingMethod, double> PlacementRanges(const RobotParams& params, const RangingSection& section, double u,
                                                double row_down_px, double row_up_px) {
  const double up_ahead_m = params.up.forward_m - params.down.forward_m;
  const auto curve = [&](CurveKind kind, double x) {
    return section.HasCurve(kind) ? section.curves.at(kind).RangeM(x) : std::numeric_limits<double>::quiet_NaN();
  };
  std::map<RangingMethod, double> ranges;
  const bool down = std::isfinite(row_down_px), up = std::isfinite(row_up_px);
  if (down) {
    ranges[RangingMethod::kFlatFloorDown] = FlatFloorRanging(params, Head::kDown).RangeM(u, row_down_px);
    if (section.HasCurve(CurveKind::kGroundDown)) ranges[RangingMethod::kGroundDown] = curve(CurveKind::kGroundDown, row_down_px);
  }
  if (up) {
    ranges[RangingMethod::kFlatFloorUp] = FlatFloorRanging(params, Head::kUp).RangeM(u, row_up_px) + up_ahead_m;
    if (section.HasCurve(CurveKind::kGroundUp)) {
      ranges[RangingMethod::kGroundUp] = curve(CurveKind::kGroundUp, row_up_px) + up_ahead_m;
    }
  }
  if (down && up) {
    ranges[RangingMethod::kStereoGeometric] = StereoRanging(params).Triangulate(u, row_down_px, u, row_up_px).range_m;
    if (section.HasCurve(CurveKind::kStereo)) ranges[RangingMethod::kStereoCurve] = curve(CurveKind::kStereo, row_up_px - row_down_px);
  }
  return ranges;
}

BandChoice ChooseByBand(const RangingSection& section, const std::map<RangingMethod, double>& candidates_m) {
  BandChoice choice;
  std::vector<double> finite;
  for (const auto& [method, range] : candidates_m) {
    if (std::isfinite(range)) finite.push_back(range);
  }
  if (finite.empty()) return choice;
  std::sort(finite.begin(), finite.end());
  const size_t n = finite.size();
  choice.reference_m = n % 2 == 1 ? finite[n / 2] : 0.5 * (finite[n / 2 - 1] + finite[n / 2]);
  if (const RangingBand* band = section.BandAt(choice.reference_m)) {
    const auto it = candidates_m.find(band->method);
    if (it != candidates_m.end() && std::isfinite(it->second)) {
      choice.method = band->method;
      choice.range_m = it->second;
      choice.band_method = true;
      return choice;
    }
  }
  // Fallback: the finite candidate with the smallest expected error there.
  double best_sigma = std::numeric_limits<double>::infinity();
  bool chosen = false;
  for (const auto& [method, range] : candidates_m) {
    if (!std::isfinite(range)) continue;
    const ErrorTable* table = section.ExpectedError(method);
    const double sigma = table ? table->SigmaM(choice.reference_m) : std::numeric_limits<double>::infinity();
    if (!chosen || sigma < best_sigma) {
      chosen = true;
      best_sigma = sigma;
      choice.method = method;
      choice.range_m = range;
    }
  }
  return choice;
}

namespace {

// Coefficient names each model needs, in order.
std::vector<std::string> CoefficientNames(CurveModel model) {
  switch (model) {
    case CurveModel::kExp1:
      return {"a", "b"};
    case CurveModel::kExp2:
      return {"a", "b", "c", "d"};
    case CurveModel::kExp2c:
      return {"a", "b", "c", "d", "e"};
  }
  return {};
}

CurveModel ParseCurveModel(const JsonFields& fields) {
  const std::string name = fields.Choice("model", {"exp1", "exp2", "exp2c"});
  for (CurveModel model : {CurveModel::kExp1, CurveModel::kExp2, CurveModel::kExp2c}) {
    if (name == CurveModelName(model)) return model;
  }
  return CurveModel::kExp2;
}

RangeCurve ParseCurve(const JsonFields& fields) {
  fields.RejectUnknownKeys({"model", "params", "valid_px", "fit"});
  RangeCurve curve;
  curve.model = ParseCurveModel(fields);
  const JsonFields params = fields.Object("params");
  const std::vector<std::string> names = CoefficientNames(curve.model);
  params.RejectUnknownKeys(std::set<std::string>(names.begin(), names.end()));
  double* coefficients[] = {&curve.a, &curve.b, &curve.c, &curve.d, &curve.e};
  for (size_t i = 0; i < names.size(); ++i) *coefficients[i] = params.Number(names[i]);
  const std::vector<double> valid = fields.Numbers("valid_px", 2);
  if (!(valid[0] < valid[1])) {
    fields.Fail("valid_px", "lower end " + FormatNumber(valid[0]) + " is not below upper end " + FormatNumber(valid[1]));
  }
  curve.valid_lo_px = valid[0];
  curve.valid_hi_px = valid[1];
  for (double end : valid) {
    if (!std::isfinite(curve.RangeM(end))) {
      fields.Fail("params", "the curve is not finite at valid_px end " + FormatNumber(end));
    }
  }
  if (fields.Has("fit")) curve.fit = fields.Raw("fit");
  return curve;
}

ErrorTable ParseErrorTable(const JsonFields& fields, const std::string& key) {
  const Json& rows = fields.Raw(key);
  const std::string path = fields.PathOf(key);
  if (!rows.is_array() || rows.empty()) {
    throw InputError(fields.file(), path, "expected a non-empty array of [distance_m, sigma_m] pairs");
  }
  ErrorTable table;
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string where = path + "[" + std::to_string(i) + "]";
    const Json& row = rows[i];
    if (!row.is_array() || row.size() != 2 || !row[0].is_number() || !row[1].is_number()) {
      throw InputError(fields.file(), where, "expected a pair [distance_m, sigma_m] of numbers");
    }
    const double distance = row[0].get<double>(), sigma = row[1].get<double>();
    if (!std::isfinite(distance) || !std::isfinite(sigma)) throw InputError(fields.file(), where, "must be finite");
    if (!(distance > 0.0)) throw InputError(fields.file(), where, "distance " + FormatNumber(distance) + " is not > 0");
    if (!(sigma > 0.0)) throw InputError(fields.file(), where, "sigma " + FormatNumber(sigma) + " is not > 0");
    if (!table.distance_m.empty() && !(distance > table.distance_m.back())) {
      throw InputError(fields.file(), where, "distances must increase strictly");
    }
    table.distance_m.push_back(distance);
    table.sigma_m.push_back(sigma);
  }
  return table;
}

// The "bands" list: sorted, non-overlapping [from_m, to_m) ranges, each naming
// a method the section can run (a curve method needs its curve).
std::vector<RangingBand> ParseBands(const JsonFields& fields, const RangingSection& section) {
  const Json& raw = fields.Raw("bands");
  if (!raw.is_array() || raw.empty()) {
    throw InputError(fields.file(), fields.PathOf("bands"), "expected a non-empty array of band objects");
  }
  std::vector<RangingBand> bands;
  const std::vector<JsonFields> entries = fields.ObjectArray("bands");
  for (size_t i = 0; i < entries.size(); ++i) {
    const JsonFields& entry = entries[i];
    entry.RejectUnknownKeys({"from_m", "to_m", "method", "expected_error_m"});
    RangingBand band;
    band.from_m = entry.Number("from_m", 0.0);
    band.to_m = entry.Number("to_m", 0.0);
    if (!(band.to_m > band.from_m)) {
      entry.Fail("to_m", "upper end " + FormatNumber(band.to_m) + " is not above from_m " + FormatNumber(band.from_m));
    }
    if (!bands.empty() && band.from_m < bands.back().to_m) {
      entry.Fail("from_m", "bands must be sorted and must not overlap: " + FormatNumber(band.from_m) +
                               " is below the previous band's to_m " + FormatNumber(bands.back().to_m));
    }
    band.method = ParseRangingMethod(entry.String("method"), fields.file(), entry.PathOf("method"));
    for (CurveKind kind : kCurveKinds) {
      if (MethodOfCurve(kind) == band.method && !section.HasCurve(kind)) {
        entry.Fail("method", std::string("method '") + RangingMethodName(band.method) + "' needs ranging.curves." +
                                 CurveKindName(kind) + ", which the section lacks");
      }
    }
    if (entry.Has("expected_error_m")) band.expected_error_m = entry.Number("expected_error_m", 1e-9);
    bands.push_back(band);
  }
  return bands;
}

// An object of error tables by method name (absent: none).
std::map<RangingMethod, ErrorTable> ParseErrorTables(const JsonFields& fields, const std::string& key) {
  std::map<RangingMethod, ErrorTable> out;
  const std::optional<JsonFields> tables = fields.OptionalObject(key);
  if (!tables) return out;
  std::set<std::string> known;
  for (RangingMethod method : kRangingMethods) known.insert(RangingMethodName(method));
  tables->RejectUnknownKeys(known);
  for (RangingMethod method : kRangingMethods) {
    if (tables->Has(RangingMethodName(method))) out[method] = ParseErrorTable(*tables, RangingMethodName(method));
  }
  return out;
}

Json ErrorTablesToJson(const std::map<RangingMethod, ErrorTable>& tables) {
  Json json = Json::object();
  for (const auto& [method, table] : tables) {
    Json rows = Json::array();
    for (size_t i = 0; i < table.distance_m.size(); ++i) rows.push_back({table.distance_m[i], table.sigma_m[i]});
    json[RangingMethodName(method)] = rows;
  }
  return json;
}

}  // namespace

RangingSection RangingSectionFromJson(const Json& json, const std::string& file) {
  const JsonFields fields(json, file, "ranging");
  fields.RejectUnknownKeys({"curves", "expected_error_m", "covariance_error_m", "row_noise_px", "bands"});
  RangingSection section;
  section.file = file;
  if (const std::optional<JsonFields> curves = fields.OptionalObject("curves")) {
    std::set<std::string> known;
    for (CurveKind kind : kCurveKinds) known.insert(CurveKindName(kind));
    curves->RejectUnknownKeys(known);
    for (CurveKind kind : kCurveKinds) {
      if (curves->Has(CurveKindName(kind))) section.curves[kind] = ParseCurve(curves->Object(CurveKindName(kind)));
    }
  }
  section.expected_error_m = ParseErrorTables(fields, "expected_error_m");
  section.covariance_error_m = ParseErrorTables(fields, "covariance_error_m");
  section.row_noise_px = fields.NumberOr("row_noise_px", 1.0, 1e-6, 100.0);
  if (fields.Has("bands")) section.bands = ParseBands(fields, section);
  return section;
}

RangingSection LoadRangingSection(const RobotParams& params, const std::string& file) {
  if (params.sections.is_object() && params.sections.contains("ranging") && !params.sections.at("ranging").is_null()) {
    return RangingSectionFromJson(params.sections.at("ranging"), file);
  }
  RangingSection section;
  section.file = file;
  return section;
}

Json RangingSectionToJson(const RangingSection& section) {
  Json json = Json::object();
  if (!section.curves.empty()) {
    Json curves = Json::object();
    for (const auto& [kind, curve] : section.curves) {
      Json params = Json::object();
      const double coefficients[] = {curve.a, curve.b, curve.c, curve.d, curve.e};
      const std::vector<std::string> names = CoefficientNames(curve.model);
      for (size_t i = 0; i < names.size(); ++i) params[names[i]] = coefficients[i];
      Json entry = {{"model", CurveModelName(curve.model)},
                    {"params", params},
                    {"valid_px", {curve.valid_lo_px, curve.valid_hi_px}}};
      if (!curve.fit.is_null()) entry["fit"] = curve.fit;
      curves[CurveKindName(kind)] = entry;
    }
    json["curves"] = curves;
  }
  if (!section.expected_error_m.empty()) json["expected_error_m"] = ErrorTablesToJson(section.expected_error_m);
  if (!section.covariance_error_m.empty()) json["covariance_error_m"] = ErrorTablesToJson(section.covariance_error_m);
  json["row_noise_px"] = section.row_noise_px;
  if (!section.bands.empty()) {
    Json bands = Json::array();
    for (const RangingBand& band : section.bands) {
      Json entry = {{"from_m", band.from_m}, {"to_m", band.to_m}, {"method", RangingMethodName(band.method)}};
      if (std::isfinite(band.expected_error_m)) entry["expected_error_m"] = band.expected_error_m;
      bands.push_back(entry);
    }
    json["bands"] = bands;
  }
  return json;
}

// ---------------------------------------------------------------------------
// Whole rows of columns.

Eigen::Vector2d RangePointXY(const Eigen::Vector2d& origin_xy_m, double range_m, double bearing_rad) {
  return origin_xy_m + range_m * Eigen::Vector2d(std::cos(bearing_rad), std::sin(bearing_rad));
}

ColumnRanger::ColumnRanger(const RobotParams& params, RangingSection ranging, const ColumnRangerOptions& options)
    : params_(params),
      ranging_(std::move(ranging)),
      options_(options),
      row_noise_px_(std::isnan(options.row_noise_px) ? ranging_.row_noise_px : options.row_noise_px),
      flat_down_(params, Head::kDown),
      flat_up_(params, Head::kUp),
      stereo_(params),
      bearing_down_(params, Head::kDown, options.bearing),
      bearing_up_(params, Head::kUp, options.bearing) {
  if (!(row_noise_px_ > 0.0) || !std::isfinite(row_noise_px_)) {
    throw InputError("", "row_noise_px", "must be a finite number > 0, got " + FormatNumber(row_noise_px_));
  }
}

ColumnRanges ColumnRanger::Range(RangingMethod method, const std::vector<double>& rows_down,
                                 const std::vector<double>& rows_up) const {
  switch (method) {
    case RangingMethod::kFlatFloorDown:
      CheckColumnCount(rows_down, params_.width, "rows_down");
      return FlatFloor(Head::kDown, rows_down);
    case RangingMethod::kFlatFloorUp:
      CheckColumnCount(rows_up, params_.width, "rows_up");
      return FlatFloor(Head::kUp, rows_up);
    case RangingMethod::kStereoGeometric:
      return StereoGeometric(rows_down, rows_up);
    case RangingMethod::kGroundDown:
    case RangingMethod::kGroundUp:
    case RangingMethod::kStereoCurve:
      return Curve(method, rows_down, rows_up);
  }
  return {};
}

ColumnRanges ColumnRanger::FlatFloor(Head head, const std::vector<double>& rows) const {
  const FlatFloorRanging& flat = head == Head::kDown ? flat_down_ : flat_up_;
  ColumnRanges columns;
  columns.method = head == Head::kDown ? RangingMethod::kFlatFloorDown : RangingMethod::kFlatFloorUp;
  std::vector<double> slopes, ray_bearings;
  flat.ColumnRangesAndSlopes(rows, &columns.range_m, &slopes, &ray_bearings);
  columns.bearing_rad = Bearings(head, rows, &ray_bearings);
  columns.sigma_m.resize(slopes.size());
  for (size_t u = 0; u < slopes.size(); ++u) columns.sigma_m[u] = std::abs(slopes[u]) * row_noise_px_;
  ReferToDownCamera(head, columns);
  return columns;
}

ColumnRanges ColumnRanger::StereoGeometric(const std::vector<double>& rows_down,
                                           const std::vector<double>& rows_up) const {
  std::vector<double> up_columns;
  const std::vector<StereoPoint> points = stereo_.TriangulateColumns(rows_down, rows_up, options_.stereo_match, &up_columns);
  ColumnRanges columns;
  columns.method = RangingMethod::kStereoGeometric;
  columns.origin_xy_m = origin_xy_m();
  columns.bearing_rad = Bearings(Head::kDown, rows_down, nullptr);
  columns.range_m.assign(points.size(), kNaN);
  columns.sigma_m.assign(points.size(), kNaN);
  columns.height_m.assign(points.size(), kNaN);
  for (size_t u = 0; u < points.size(); ++u) {
    if (!std::isfinite(points[u].range_m)) continue;
    columns.range_m[u] = points[u].range_m;
    columns.height_m[u] = points[u].height_m;
    const double u_up = up_columns[u];
    const Eigen::Vector2d slopes =
        stereo_.RangeSlopesMPerPx(static_cast<double>(u), rows_down[u], u_up, InterpolateRow(rows_up, u_up));
    columns.sigma_m[u] = slopes.norm() * row_noise_px_;  // the two rows' errors independent
  }
  return columns;
}

ColumnRanges ColumnRanger::Curve(RangingMethod method, const std::vector<double>& rows_down,
                                 const std::vector<double>& rows_up) const {
  const CurveKind kind = method == RangingMethod::kGroundDown ? CurveKind::kGroundDown
                         : method == RangingMethod::kGroundUp ? CurveKind::kGroundUp
                                                              : CurveKind::kStereo;
  const RangeCurve& curve = ranging_.Curve(kind, RangingMethodName(method));
  const Head head = kind == CurveKind::kGroundUp ? Head::kUp : Head::kDown;
  if (kind != CurveKind::kGroundUp) CheckColumnCount(rows_down, params_.width, "rows_down");
  if (kind != CurveKind::kGroundDown) CheckColumnCount(rows_up, params_.width, "rows_up");
  const std::vector<double>& rows = head == Head::kDown ? rows_down : rows_up;
  ColumnRanges columns;
  columns.method = method;
  columns.bearing_rad = Bearings(head, rows, nullptr);
  columns.range_m.assign(rows.size(), kNaN);
  columns.sigma_m.assign(rows.size(), kNaN);
  // The stereo curve's x is a difference of two rows, each with the row noise.
  const double x_noise = row_noise_px_ * (kind == CurveKind::kStereo ? std::sqrt(2.0) : 1.0);
  const double yaw = DegToRad(params_.head(head).yaw_deg);
  for (size_t u = 0; u < rows.size(); ++u) {
    const double x = kind == CurveKind::kStereo ? rows_up[u] - rows_down[u] : rows[u];
    const double value = curve.RangeM(x);
    if (!std::isfinite(value)) continue;
    const double stretch = options_.curves_give_forward_distance ? 1.0 / std::cos(columns.bearing_rad[u] - yaw) : 1.0;
    if (!(stretch > 0.0) || !std::isfinite(stretch)) continue;
    columns.range_m[u] = value * stretch;
    columns.sigma_m[u] = std::abs(curve.SlopeMPerPx(x)) * x_noise * stretch;
  }
  ReferToDownCamera(head, columns);
  return columns;
}

std::vector<double> ColumnRanger::Bearings(Head head, const std::vector<double>& rows,
                                           const std::vector<double>* ray_bearings) const {
  const BearingModel& model = head == Head::kDown ? bearing_down_ : bearing_up_;
  if (model.mode() != BearingMode::kExact || !ray_bearings) return model.ColumnBearingsRad(rows);
  // The exact bearings of the rows' rays are known; only columns without a row remain.
  std::vector<double> bearings = *ray_bearings;
  for (size_t u = 0; u < bearings.size(); ++u) {
    if (std::isnan(bearings[u])) bearings[u] = model.BearingRad(static_cast<double>(u), kNaN);
  }
  return bearings;
}

void ColumnRanger::ReferToDownCamera(Head head, ColumnRanges& columns) const {
  const Eigen::Vector2d down_xy = origin_xy_m();
  columns.origin_xy_m = down_xy;
  if (head == Head::kDown) return;
  const Eigen::Vector2d own_xy = flat_up_.rays().centre_robot().head<2>();
  for (size_t u = 0; u < columns.range_m.size(); ++u) {
    if (!std::isfinite(columns.range_m[u])) continue;
    const Eigen::Vector2d offset = RangePointXY(own_xy, columns.range_m[u], columns.bearing_rad[u]) - down_xy;
    columns.range_m[u] = offset.norm();
    columns.bearing_rad[u] = std::atan2(offset.y(), offset.x());
  }
}

}  // namespace rovio
