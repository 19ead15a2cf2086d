#pragma once

// Ranging: image rows to metres. Per image column the obstacle finder gives the
// row where the visible floor ends (NaN: none); these models turn it into the
// horizontal range of that point from a camera centre.
//
//  - FlatFloorRanging: exact pinhole + lens + head pose, the point on the floor
//    z = 0 (the first paper's equation 1 with a tilted, distorting camera), and
//    the range's derivative with respect to the row (metres per pixel).
//  - StereoRanging: the same point seen by the down and the up head; triangulated
//    in the vertical plane to its horizontal distance and height (the first
//    paper's equations 2-4, for two heads of any height, pitch and offset).
//  - RangeCurve: the second paper's fitted curves (its equation 2): exp1, exp2,
//    exp2c of the row (ground) or of the row difference up - down (stereo),
//    read from the parameter file's "ranging" section (RangingSection).
//  - ColumnRanger: one of these methods applied to every column, with bearings
//    and a pixel-noise standard deviation, all referred to the down camera.
//
// docs/ranging.md gives the equations and the "ranging" JSON format.

#include <Eigen/Core>

#include <array>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "core/bearing.h"
#include "core/json_fields.h"
#include "core/robot_params.h"

namespace rovio {

// The ways to get a range; also the keys of ranging.expected_error_m.
enum class RangingMethod {
  kFlatFloorDown,    // "flat_floor_down": pinhole on the floor, down head
  kFlatFloorUp,      // "flat_floor_up"
  kStereoGeometric,  // "stereo_geometric": triangulation of the down and up rows
  kGroundDown,       // "ground_down": fitted curve of the down row
  kGroundUp,         // "ground_up": fitted curve of the up row
  kStereoCurve,      // "stereo": fitted curve of v_up - v_down
};
inline constexpr std::array<RangingMethod, 6> kRangingMethods = {
    RangingMethod::kFlatFloorDown, RangingMethod::kFlatFloorUp, RangingMethod::kStereoGeometric,
    RangingMethod::kGroundDown,    RangingMethod::kGroundUp,    RangingMethod::kStereoCurve};

const char* RangingMethodName(RangingMethod method);
RangingMethod ParseRangingMethod(const std::string& name, const std::string& file, const std::string& field);

// ---------------------------------------------------------------------------
// a. Flat floor.

// Horizontal distance at which a ray from a camera `height_m` above the floor
// meets it: height * |r_xy| / -r_z. NaN when the ray does not go down.
double FloorRangeOfRay(const Eigen::Vector3d& ray_robot, double height_m);

class FlatFloorRanging {
 public:
  FlatFloorRanging(const RobotParams& params, Head head);

  // Horizontal range (m) from the camera centre to the floor point seen at pixel
  // (u, v). NaN for a non-finite v or a pixel at or above the horizon.
  double RangeM(double u, double v) const;
  // d range / d v in metres per pixel (negative: lower rows are nearer). A row
  // error of s pixels moves the range by about |slope| * s: the papers' error
  // growth with distance (slope ~ -d^2 / (h fy) for a level camera).
  double RangeSlopeMPerPx(double u, double v) const;

  // Per column u = 0 .. width-1 of `rows_px` (NaN: no boundary in that column).
  std::vector<double> ColumnRangesM(const std::vector<double>& rows_px) const;
  std::vector<double> ColumnSlopesMPerPx(const std::vector<double>& rows_px) const;
  // Several at once (one undistortion pass); any output may be null. The
  // bearings are the exact model's (BearingMode::kExact), NaN where the row is.
  void ColumnRangesAndSlopes(const std::vector<double>& rows_px, std::vector<double>* ranges_m,
                             std::vector<double>* slopes_m_per_px, std::vector<double>* bearings_rad = nullptr) const;

  const HeadRays& rays() const { return rays_; }

 private:
  // Robot-frame ray of a normalised undistorted point, and its derivative along the image row.
  Eigen::Vector3d RayOf(const Eigen::Vector2d& normalized) const;
  Eigen::Vector3d RayRowDerivative(const Eigen::Vector2d& normalized) const;

  HeadRays rays_;
};

// ---------------------------------------------------------------------------
// b. Head up/down stereo.

struct StereoPoint {
  double range_m = std::numeric_limits<double>::quiet_NaN();      // horizontal, from the down camera centre
  double height_m = std::numeric_limits<double>::quiet_NaN();     // above the floor (equation 3's h_obj)
  double bearing_rad = std::numeric_limits<double>::quiet_NaN();  // of the down ray, counter-clockwise
};

// How a down column finds its partner in the up image.
enum class StereoMatch {
  kSameColumn,  // the paper's: the same column u in both images
  // The up column (fractional, rows interpolated) where the triangulated point
  // projects, iterated from the flat-floor guess: the two rays then see the same
  // point even where the lateral head offset, the pitches and the lens move it
  // sideways between the images.
  kSamePoint,
};

class StereoRanging {
 public:
  explicit StereoRanging(const RobotParams& params);

  // The point seen at (u_down, v_down) in the down image and (u_up, v_up) in the
  // up image. Each ray rises or falls by k = -r_z / |r_xy| per metre of
  // horizontal travel; with the up camera's horizontal offset along the down
  // ray's bearing D = (C_down - C_up)_xy . e_down and c = e_up . e_down:
  //   h_down - k_down * rho = h_up - k_up * (rho + D) / c
  //   rho = (h_up - h_down - k_up D / c) / (k_up / c - k_down),  z = h_down - k_down rho.
  // NaN (all fields) when the rays do not converge in front of the cameras.
  StereoPoint Triangulate(double u_down, double v_down, double u_up, double v_up) const;
  StereoPoint TriangulateRays(const Eigen::Vector3d& ray_down, const Eigen::Vector3d& ray_up) const;
  // (d rho / d v_down, d rho / d v_up) in metres per pixel.
  Eigen::Vector2d RangeSlopesMPerPx(double u_down, double v_down, double u_up, double v_up) const;

  // Per down column u: the triangulated point of rows_down[u] with its partner
  // in rows_up. `up_columns`, when given, receives the (fractional) up column
  // used, NaN when there was none.
  std::vector<StereoPoint> TriangulateColumns(const std::vector<double>& rows_down,
                                              const std::vector<double>& rows_up, StereoMatch match,
                                              std::vector<double>* up_columns = nullptr) const;

  // The point in the robot frame: down camera centre + range along the bearing, at its height.
  Eigen::Vector3d PointRobot(const StereoPoint& point) const;

  const HeadRays& down() const { return down_; }
  const HeadRays& up() const { return up_; }

 private:
  // The fractional up column partnering down pixel (u, v_down); NaN when none.
  double MatchSamePoint(double u, double v_down, const std::vector<double>& rows_up) const;

  HeadRays down_;
  HeadRays up_;
};

// ---------------------------------------------------------------------------
// c. Fitted curves and the parameter file's "ranging" section.

enum class CurveModel { kExp1, kExp2, kExp2c };
const char* CurveModelName(CurveModel model);  // "exp1" / "exp2" / "exp2c"

// The curves the section may hold; names are the JSON keys.
enum class CurveKind { kGroundDown, kGroundUp, kStereo };
inline constexpr std::array<CurveKind, 3> kCurveKinds = {CurveKind::kGroundDown, CurveKind::kGroundUp,
                                                         CurveKind::kStereo};
const char* CurveKindName(CurveKind kind);  // "ground_down" / "ground_up" / "stereo"
RangingMethod MethodOfCurve(CurveKind kind);

// exp1:  a e^(b x)
// exp2:  a e^(b x) + c e^(d x)
// exp2c: a e^(b x) + c e^(d x) + e
// x in pixels (the row v for ground curves, v_up - v_down for stereo), result in
// metres. Unused coefficients are 0.
struct RangeCurve {
  CurveModel model = CurveModel::kExp2;
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0, e = 0.0;
  double valid_lo_px = 0.0;  // inclusive
  double valid_hi_px = 0.0;
  Json fit;  // optional provenance of the fit, kept as it is (null when absent)

  // NaN outside [valid_lo_px, valid_hi_px], for a NaN x, or when not finite.
  double RangeM(double x_px) const;
  double SlopeMPerPx(double x_px) const;  // d range / d x, NaN where RangeM is
};

// Expected standard deviation of a method's range against distance:
// piecewise linear in distance; constant below the first entry, the last
// segment's line (never below the last value) beyond the last.
struct ErrorTable {
  std::vector<double> distance_m;  // strictly increasing, > 0
  std::vector<double> sigma_m;     // > 0

  double SigmaM(double distance_m) const;  // NaN for a NaN distance
};

// One entry of the section's "bands" list: the method calibration found best
// for ranges in [from_m, to_m) (cross-validated, `rovio calibrate`), and the
// error it measured for it there.
struct RangingBand {
  double from_m = 0.0;
  double to_m = 0.0;
  RangingMethod method = RangingMethod::kFlatFloorDown;
  double expected_error_m = std::numeric_limits<double>::quiet_NaN();  // optional
};

// What ChooseByBand picked at one place (a column or a segment).
struct BandChoice {
  RangingMethod method = RangingMethod::kFlatFloorDown;
  double range_m = std::numeric_limits<double>::quiet_NaN();  // NaN: no candidate had a range
  double reference_m = std::numeric_limits<double>::quiet_NaN();  // median of the candidates
  bool band_method = false;  // the band's own method (false: its fallback)
};

struct RangingSection {
  std::string file;  // the parameter file, for error messages
  std::map<CurveKind, RangeCurve> curves;
  std::map<RangingMethod, ErrorTable> expected_error_m;
  // What the calibration's covariance predicts for a method (the fitted
  // parameters' uncertainty carried to the range, with the row noise): the
  // flat-floor fit's prediction per head, optional.
  std::map<RangingMethod, ErrorTable> covariance_error_m;
  double row_noise_px = 1.0;  // standard deviation of a boundary row, for the pixel-noise model
  std::vector<RangingBand> bands;  // sorted, non-overlapping; empty when absent

  bool HasCurve(CurveKind kind) const { return curves.count(kind) > 0; }
  // The curve, or InputError "FILE: ranging.curves.KIND: missing: method 'METHOD' needs it".
  const RangeCurve& Curve(CurveKind kind, const std::string& method) const;
  const ErrorTable* ExpectedError(RangingMethod method) const;  // nullptr when absent
  const ErrorTable* CovarianceError(RangingMethod method) const;  // nullptr when absent
  // The band holding `distance_m`: below the first band the first, beyond the
  // last the last, in a gap between two the nearer. nullptr without bands or
  // for a NaN distance.
  const RangingBand* BandAt(double distance_m) const;
};

// The bands' choice among candidate ranges of one place (method -> range, NaN
// allowed): the reference distance is the median of the finite candidates (as
// FuseInverseVariance evaluates its sigmas), the band holding it names the
// method, and its candidate is returned when finite. Otherwise the finite
// candidate whose expected error at the reference is smallest (expected_error_m
// table; methods without one last), `band_method` false. Without bands: that
// fallback alone.
BandChoice ChooseByBand(const RangingSection& section, const std::map<RangingMethod, double>& candidates_m);

// Every runtime method's range of one obstacle placement square ahead (a
// calibration frame): seen at row `row_down_px` of the down image and / or
// `row_up_px` of the up image (NaN: not seen) in column `u`, each range from
// the down camera (an up range plus the up camera's offset ahead of the down
// one). Curve methods only when the section has their curve (NaN outside its
// valid rows, as at runtime); stereo only when both rows are given. The
// candidates ChooseByBand takes.
std::map<RangingMethod, double> PlacementRanges(const RobotParams& params, const RangingSection& section, double u,
                                                double row_down_px, double row_up_px);

// Parses and validates a "ranging" section (`json` is the section's value).
RangingSection RangingSectionFromJson(const Json& json, const std::string& file);
// params.sections["ranging"], or an empty section (no curves, no tables) when absent.
RangingSection LoadRangingSection(const RobotParams& params, const std::string& file);
Json RangingSectionToJson(const RangingSection& section);

// ---------------------------------------------------------------------------
// Whole rows of columns.

// One method's result per image column (u = index into the method's image:
// the down image, or the up image for flat_floor_up and ground_up). Range and
// bearing are from the down camera centre `origin_xy_m` (robot frame), whatever
// head the method used, so that methods can be compared and fused.
struct ColumnRanges {
  RangingMethod method = RangingMethod::kFlatFloorDown;
  Eigen::Vector2d origin_xy_m = Eigen::Vector2d::Zero();
  std::vector<double> range_m;      // NaN: no range in this column
  std::vector<double> bearing_rad;  // every column (also those without a range)
  std::vector<double> sigma_m;      // pixel-noise model |d range / d row| * row noise
  std::vector<double> height_m;     // stereo_geometric: the point's height; empty otherwise
};

// Floor-plan point (robot frame) at `range_m` and `bearing_rad` from `origin_xy_m`.
Eigen::Vector2d RangePointXY(const Eigen::Vector2d& origin_xy_m, double range_m, double bearing_rad);

struct ColumnRangerOptions {
  BearingMode bearing = BearingMode::kExact;
  StereoMatch stereo_match = StereoMatch::kSamePoint;  // stereo_geometric only
  // The rows of a level, undistorted camera depend only on a floor point's
  // forward distance along the optical axis, and the curves are fitted on
  // obstacles square ahead, so a curve gives that forward distance; the range is
  // it / cos(bearing - head yaw). false: the curve's value is the range (the
  // paper's use, ~9 % short at the image edges).
  bool curves_give_forward_distance = true;
  double row_noise_px = std::numeric_limits<double>::quiet_NaN();  // NaN: the section's
};

class ColumnRanger {
 public:
  ColumnRanger(const RobotParams& params, RangingSection ranging, const ColumnRangerOptions& options = {});

  // `rows_down`, `rows_up`: per column of the down / up image (NaN: none), each
  // `width` long (InputError otherwise); a method only reads the rows it needs
  // (pass {} for the other). A curve method whose curve is missing throws
  // InputError naming ranging.curves.KIND.
  ColumnRanges Range(RangingMethod method, const std::vector<double>& rows_down,
                     const std::vector<double>& rows_up) const;

  const RangingSection& ranging() const { return ranging_; }
  double row_noise_px() const { return row_noise_px_; }
  Eigen::Vector2d origin_xy_m() const { return flat_down_.rays().centre_robot().head<2>(); }

 private:
  ColumnRanges FlatFloor(Head head, const std::vector<double>& rows) const;
  ColumnRanges StereoGeometric(const std::vector<double>& rows_down, const std::vector<double>& rows_up) const;
  ColumnRanges Curve(RangingMethod method, const std::vector<double>& rows_down,
                     const std::vector<double>& rows_up) const;
  // Per-column bearings of `head` in the chosen mode; `ray_bearings` (exact, NaN
  // where no row) saves recomputing them in exact mode.
  std::vector<double> Bearings(Head head, const std::vector<double>& rows,
                               const std::vector<double>* ray_bearings) const;
  // Range and bearing from `head`'s camera centre, referred to the down camera's.
  void ReferToDownCamera(Head head, ColumnRanges& columns) const;

  RobotParams params_;
  RangingSection ranging_;
  ColumnRangerOptions options_;
  double row_noise_px_;
  FlatFloorRanging flat_down_;
  FlatFloorRanging flat_up_;
  StereoRanging stereo_;
  BearingModel bearing_down_;
  BearingModel bearing_up_;
};

}  // namespace rovio
