#include "core/rotation_estimation.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/grey_image.h"
#include "core/segments.h"
#include "core/surf.h"

namespace rovio {
namespace {

constexpr char kOptionsField[] = "rotation";
constexpr int kPhaseRowStep = 2;  // phase correlation keeps every other row (image pixels per band row)

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

void RequireOption(bool condition, const std::string& name, double value, const std::string& expected) {
  if (condition && std::isfinite(value)) return;
  std::ostringstream problem;
  problem << "value " << value << " is invalid (expected " << expected << ")";
  throw InputError("", std::string(kOptionsField) + "." + name, problem.str());
}

void ValidateOptions(const RotationOptions& o) {
  RequireOption(o.band_top_fraction >= 0.0 && o.band_top_fraction < 1.0, "band_top_fraction",
                o.band_top_fraction, "[0, 1)");
  RequireOption(o.band_bottom_fraction > o.band_top_fraction && o.band_bottom_fraction <= 1.0,
                "band_bottom_fraction", o.band_bottom_fraction, "(band_top_fraction, 1]");
  RequireOption(o.max_features >= 1, "max_features", o.max_features, ">= 1");
  RequireOption(o.sift_contrast_threshold > 0.0, "sift_contrast_threshold", o.sift_contrast_threshold, "> 0");
  RequireOption(o.orb_fast_threshold >= 1 && o.orb_fast_threshold <= 254, "orb_fast_threshold",
                o.orb_fast_threshold, "[1, 254]");
  RequireOption(o.akaze_threshold > 0.0, "akaze_threshold", o.akaze_threshold, "> 0");
  RequireOption(o.surf_hessian_threshold > 0.0, "surf_hessian_threshold", o.surf_hessian_threshold, "> 0");
  RequireOption(o.ratio_test > 0.0 && o.ratio_test <= 1.0, "ratio_test", o.ratio_test, "(0, 1]");
  RequireOption(o.max_row_difference_px > 0.0, "max_row_difference_px", o.max_row_difference_px, "> 0");
  RequireOption(o.max_orientation_difference_deg > 0.0 && o.max_orientation_difference_deg <= 180.0,
                "max_orientation_difference_deg", o.max_orientation_difference_deg, "(0, 180]");
  RequireOption(o.max_scale_ratio >= 1.0, "max_scale_ratio", o.max_scale_ratio, ">= 1");
  RequireOption(o.outlier_sigmas > 0.0, "outlier_sigmas", o.outlier_sigmas, "> 0");
  RequireOption(o.prediction_margin_deg >= 0.0 && o.prediction_margin_deg <= 180.0, "prediction_margin_deg",
                o.prediction_margin_deg, "[0, 180]");
  RequireOption(o.min_inliers >= 1, "min_inliers", o.min_inliers, ">= 1");
  RequireOption(o.max_spread_deg > 0.0, "max_spread_deg", o.max_spread_deg, "> 0");
  RequireOption(o.min_inlier_fraction >= 0.0 && o.min_inlier_fraction <= 1.0, "min_inlier_fraction",
                o.min_inlier_fraction, "[0, 1]");
  RequireOption(o.min_phase_response >= 0.0 && o.min_phase_response <= 1.0, "min_phase_response",
                o.min_phase_response, "[0, 1]");
  RequireOption(o.min_phase_correlation >= -1.0 && o.min_phase_correlation <= 1.0, "min_phase_correlation",
                o.min_phase_correlation, "[-1, 1]");
  RequireOption(o.phase_highpass_sigma_px > 0.0, "phase_highpass_sigma_px", o.phase_highpass_sigma_px, "> 0");
}

void ValidateHints(const RotationHints& hints, int width) {
  if (hints.predicted_yaw_rad && !std::isfinite(*hints.predicted_yaw_rad)) {
    throw InputError("", "hints.predicted_yaw_rad", "value is not finite");
  }
  const std::vector<double>& rows = hints.before_boundary_row_px;
  if (!rows.empty() && rows.size() != static_cast<size_t>(width)) {
    throw InputError("", "hints.before_boundary_row_px", std::to_string(rows.size()) + " values for an image " +
                                                             std::to_string(width) + " columns wide");
  }
  const std::vector<double>& range = hints.before_range_m;
  if (range.empty()) return;
  if (range.size() != static_cast<size_t>(width)) {
    throw InputError("", "hints.before_range_m", std::to_string(range.size()) + " values for an image " +
                                                     std::to_string(width) + " columns wide");
  }
  for (size_t u = 0; u < range.size(); ++u) {
    if (range[u] <= 0.0) {  // NaN (unknown) and +inf (far) are fine
      throw InputError("", "hints.before_range_m[" + std::to_string(u) + "]",
                       "range " + std::to_string(range[u]) + " m is not positive");
    }
  }
}


double MedianAbsoluteDeviation(const std::vector<double>& values, double median) {
  std::vector<double> deviations;
  deviations.reserve(values.size());
  for (double v : values) deviations.push_back(std::abs(v - median));
  return MedianOfFinite(std::move(deviations));
}

double WrapAngleRad(double angle) { return std::remainder(angle, 2.0 * kPi); }
double WrapAngleDeg(double angle) { return std::remainder(angle, 360.0); }

cv::Ptr<cv::Feature2D> MakeDetector(const RotationOptions& o) {
  switch (o.method) {
    case RotationMethod::kSift:
      return cv::SIFT::create(o.max_features, 3, o.sift_contrast_threshold);
    case RotationMethod::kOrb:
      // Few pyramid levels: a turn in place does not change the scale of what is seen.
      return cv::ORB::create(o.max_features, 1.2f, 4, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                             o.orb_fast_threshold);
    case RotationMethod::kAkaze:
      return cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, static_cast<float>(o.akaze_threshold));
    case RotationMethod::kSurf: {
      SurfOptions surf;
      surf.hessian_threshold = o.surf_hessian_threshold;
      surf.max_features = o.max_features;
      return UprightSurf::create(surf);
    }
    case RotationMethod::kPhase:
      break;
  }
  return nullptr;
}

struct ImageFeatures {
  std::vector<cv::KeyPoint> keypoints;  // full-image pixel coordinates
  cv::Mat descriptors;
};

// Detects in `region` of `grey` and moves the keypoints back to image coordinates.
ImageFeatures DetectFeatures(cv::Feature2D& detector, const cv::Mat& grey, const cv::Rect& region) {
  ImageFeatures features;
  detector.detectAndCompute(grey(region), cv::noArray(), features.keypoints, features.descriptors);
  for (cv::KeyPoint& k : features.keypoints) k.pt += cv::Point2f(region.tl());
  return features;
}

// Lowe's ratio test from `before` to `after`; with `cross_check`, also the best
// match back from `after` must be the same feature. With `same_laplacian`
// (SURF), only features whose Laplacian signs (class_id) agree are candidates.
std::vector<cv::DMatch> RatioTestMatches(const ImageFeatures& before, const ImageFeatures& after,
                                         int norm, double ratio, bool cross_check, bool same_laplacian) {
  std::vector<cv::DMatch> kept;
  if (before.descriptors.empty() || after.descriptors.empty()) return kept;
  cv::BFMatcher matcher(norm);
  const cv::Mat mask = same_laplacian ? SurfLaplacianMask(before.keypoints, after.keypoints) : cv::Mat();
  std::vector<std::vector<cv::DMatch>> forward;
  matcher.knnMatch(before.descriptors, after.descriptors, forward, 2, mask);
  // One list per `after` feature (not compacted), so that it can be indexed.
  std::vector<std::vector<cv::DMatch>> backward;
  if (cross_check) {
    matcher.knnMatch(after.descriptors, before.descriptors, backward, 1, mask.empty() ? cv::Mat() : cv::Mat(mask.t()));
  }
  for (const std::vector<cv::DMatch>& candidates : forward) {
    if (candidates.empty()) continue;
    const cv::DMatch& best = candidates[0];
    if (candidates.size() > 1 && !(best.distance < ratio * candidates[1].distance)) continue;
    if (cross_check) {
      const std::vector<cv::DMatch>& back = backward[best.trainIdx];
      if (back.empty() || back[0].trainIdx != best.queryIdx) continue;
    }
    kept.push_back(best);
  }
  return kept;
}

// Columns of each image that a turn of about `predicted_shift_px` (content
// moving right when > 0) can make overlap, widened by `margin_px`.
std::pair<cv::Range, cv::Range> OverlapColumns(int width, double predicted_shift_px, double margin_px) {
  const auto clamp = [width](double x) { return static_cast<int>(std::clamp(std::lround(x), 0L, long{width})); };
  const double s = predicted_shift_px;
  if (s >= 0.0) {
    return {cv::Range(0, clamp(width - s + margin_px)), cv::Range(clamp(s - margin_px), width)};
  }
  return {cv::Range(clamp(-s - margin_px), width), cv::Range(0, clamp(width + s + margin_px))};
}

// Azimuth (counter-clockwise from robot x) and elevation of pixel rays.
struct RayAngles {
  std::vector<double> azimuth_rad;
  std::vector<double> elevation_rad;
};

RayAngles PixelRayAngles(const CameraModel& camera, const Eigen::Matrix3d& camera_to_robot,
                         const std::vector<cv::Point2d>& pixels) {
  RayAngles angles;
  const std::vector<cv::Point2d> normalized = camera.UndistortMany(pixels);
  for (const cv::Point2d& n : normalized) {
    const Eigen::Vector3d d = camera_to_robot * Eigen::Vector3d(n.x, n.y, 1.0);
    angles.azimuth_rad.push_back(std::atan2(d.y(), d.x()));
    angles.elevation_rad.push_back(std::atan2(d.z(), std::hypot(d.x(), d.y())));
  }
  return angles;
}

// The turn that moves a point seen from the camera (at `camera_xy` on the floor
// plan, robot frame) along azimuth `before_azimuth` at horizontal range
// `range_m` to azimuth `after_azimuth`. The point stays on its circle about the
// rotation axis; the after ray meets that circle where the point now is. Without
// a usable range (NaN, inf, or the ray missing the circle) it is the azimuth
// difference, exact for distant points.
double TurnWithParallax(const Eigen::Vector2d& camera_xy, double before_azimuth, double after_azimuth,
                        double range_m) {
  const double far_field = WrapAngleRad(before_azimuth - after_azimuth);
  if (!std::isfinite(range_m)) return far_field;
  const Eigen::Vector2d point =
      camera_xy + range_m * Eigen::Vector2d(std::cos(before_azimuth), std::sin(before_azimuth));
  const Eigen::Vector2d ray(std::cos(after_azimuth), std::sin(after_azimuth));
  // |camera_xy + t ray| = |point|, the far root (t > 0 ahead of the camera).
  const double b = camera_xy.dot(ray);
  const double discriminant = b * b - camera_xy.squaredNorm() + point.squaredNorm();
  if (discriminant < 0.0) return far_field;
  const Eigen::Vector2d moved = camera_xy + (-b + std::sqrt(discriminant)) * ray;
  return WrapAngleRad(std::atan2(point.y(), point.x()) - std::atan2(moved.y(), moved.x()));
}

// Range hint of the column holding pixel u (NaN when there is none).
double RangeAtColumn(const std::vector<double>& range_m, double u) {
  if (range_m.empty()) return std::numeric_limits<double>::quiet_NaN();
  const long column = std::clamp(std::lround(u), 0L, static_cast<long>(range_m.size()) - 1);
  return range_m[column];
}

// The range whose parallax matches what a global shift of the band measures.
// Phase correlation locks onto the band's vertical edges, so the columns count
// by their horizontal gradient energy (`weights`); a parallax shift goes as
// 1 / range, so their inverse ranges are averaged. Only the before image's
// columns that a shift of `shift_px` keeps in view count. NaN when none has a
// finite range.
double OverlapEffectiveRange(const std::vector<double>& range_m, const std::vector<double>& weights,
                             double shift_px) {
  const long width = static_cast<long>(range_m.size());
  const long shift = std::clamp(std::lround(shift_px), -width, width);
  const long first = std::max(0L, -shift), last = std::min(width, width - shift);
  double weight_sum = 0.0, inverse_sum = 0.0;
  for (long u = first; u < last; ++u) {
    if (!std::isfinite(range_m[u]) || range_m[u] <= 0.0) continue;
    weight_sum += weights[u];
    inverse_sum += weights[u] / range_m[u];
  }
  if (!(weight_sum > 0.0) || !(inverse_sum > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return weight_sum / inverse_sum;
}

// Per column of the band's rows: the sum of |d grey / du|.
std::vector<double> ColumnEdgeEnergy(const cv::Mat& grey_band) {
  cv::Mat dx;
  cv::Sobel(grey_band, dx, CV_32F, 1, 0, 3);
  cv::Mat energy;
  cv::reduce(cv::abs(dx), energy, 0, cv::REDUCE_SUM, CV_64F);
  return std::vector<double>(energy.ptr<double>(0), energy.ptr<double>(0) + energy.cols);
}

// Robust centre of per-match angles: drops those beyond outlier_sigmas robust
// sigmas of the median, then gives the median and MAD of the rest.
struct RobustCentre {
  double median = std::numeric_limits<double>::quiet_NaN();
  double mad = std::numeric_limits<double>::quiet_NaN();
  std::vector<size_t> inliers;
};

RobustCentre RobustMedian(const std::vector<double>& values, double sigmas, double min_tolerance) {
  RobustCentre centre;
  if (values.empty()) return centre;
  const double median = MedianOfFinite(values);
  const double tolerance =
      std::max(min_tolerance, sigmas * 1.4826 * MedianAbsoluteDeviation(values, median));
  std::vector<double> kept;
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::abs(values[i] - median) <= tolerance) {
      centre.inliers.push_back(i);
      kept.push_back(values[i]);
    }
  }
  centre.median = MedianOfFinite(kept);
  centre.mad = MedianAbsoluteDeviation(kept, centre.median);
  return centre;
}

// Normalised cross-correlation of the parts of two bands that overlap when
// `after` is `before` moved right by `shift_px` (rounded); NaN when they hardly
// overlap or one part is flat.
double OverlapCorrelation(const cv::Mat& before, const cv::Mat& after, double shift_px) {
  const int width = before.cols;
  const int shift = static_cast<int>(std::lround(std::clamp(shift_px, -double(width), double(width))));
  const cv::Range columns(std::max(0, -shift), std::min(width, width - shift));
  if (columns.size() < 16) return std::numeric_limits<double>::quiet_NaN();
  const cv::Mat a = before.colRange(columns);
  const cv::Mat b = after.colRange(columns.start + shift, columns.end + shift);
  cv::Scalar mean_a, deviation_a, mean_b, deviation_b;
  cv::meanStdDev(a, mean_a, deviation_a);
  cv::meanStdDev(b, mean_b, deviation_b);
  if (!(deviation_a[0] > 0.0 && deviation_b[0] > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const cv::Mat centred_a = a - mean_a, centred_b = b - mean_b;
  return centred_a.dot(centred_b) / (static_cast<double>(a.total()) * deviation_a[0] * deviation_b[0]);
}

// Smallest even size >= n that cv::dft handles fast. Even: OpenCV 4.6's
// phaseCorrelate is half a pixel off for odd DFT sizes (its quadrant swap).
int EvenDftSize(int n) {
  int size = cv::getOptimalDFTSize(n);
  while (size % 2 != 0) size = cv::getOptimalDFTSize(size + 1);
  return size;
}

// The window applied, then zero padding to at least twice the width, so that
// shifts up to the full width are not aliased (the DFT is circular).
cv::Mat WindowedAndPadded(const cv::Mat& band, const cv::Mat& window) {
  const int cols = EvenDftSize(2 * band.cols), rows = EvenDftSize(band.rows);
  const cv::Mat centred = band - cv::mean(band)[0];
  cv::Mat padded;
  cv::copyMakeBorder(centred.mul(window), padded, 0, rows - band.rows, 0, cols - band.cols, cv::BORDER_CONSTANT,
                     0.0);
  return padded;
}

}  // namespace

const char* RotationMethodName(RotationMethod method) {
  switch (method) {
    case RotationMethod::kSift:
      return "sift";
    case RotationMethod::kOrb:
      return "orb";
    case RotationMethod::kAkaze:
      return "akaze";
    case RotationMethod::kPhase:
      return "phase";
    case RotationMethod::kSurf:
      return "surf";
  }
  return "?";
}

RotationMethod ParseRotationMethod(const std::string& name, const std::string& file,
                                   const std::string& field) {
  for (RotationMethod m : {RotationMethod::kSift, RotationMethod::kOrb, RotationMethod::kAkaze,
                           RotationMethod::kPhase, RotationMethod::kSurf}) {
    if (name == RotationMethodName(m)) return m;
  }
  throw InputError(file, field, "unknown value \"" + name + "\" (expected sift|orb|akaze|phase|surf)");
}

RotationEstimator::RotationEstimator(const RobotParams& params, Head head, const RotationOptions& options)
    : params_(params),
      options_(options),
      camera_(params.camera, params.width, params.height),
      camera_to_robot_(CameraToRobot(params.head(head)).linear()),
      camera_xy_m_(CameraToRobot(params.head(head)).translation().head<2>()),
      camera_height_m_(params.head(head).height_m) {
  ValidateOptions(options_);
  if (params.width < 16 || params.height < 16) {
    throw InputError("", "image", "image size " + SizeText({params.width, params.height}) +
                                      " is too small (at least 16x16)");
  }
  if (!(params.camera.fx > 0.0) || !(params.camera.fy > 0.0)) {
    throw InputError("", "camera", "focal lengths must be positive and finite");
  }
  if (options_.shift_to_angle == ShiftToAngle::kLinear && !(params.hfov_deg > 0.0 && params.hfov_deg < 180.0)) {
    throw InputError("", "hfov_deg", "the linear shift-to-angle rule needs hfov_deg in (0, 180)");
  }
  const int top = static_cast<int>(std::lround(options_.band_top_fraction * params.height));
  const int bottom = static_cast<int>(std::lround(options_.band_bottom_fraction * params.height));
  if (bottom - top < 16) {
    throw InputError("", std::string(kOptionsField) + ".band_bottom_fraction",
                     "the band of rows is " + std::to_string(bottom - top) + " px high (at least 16)");
  }
  band_rows_ = cv::Range(top, bottom);
  if (options_.method == RotationMethod::kPhase) {
    cv::Size band_size(params.width, band_rows_.size() / kPhaseRowStep);
    if (options_.shift_to_angle == ShiftToAngle::kCameraModel) {
      BuildCylinderMap();
      band_size = cylinder_map_x_.size();
    }
    cv::createHanningWindow(phase_window_, band_size, CV_32F);
  }
}

// The band resampled on a grid of azimuth (columns, decreasing to the right like
// the image) and elevation (rows, decreasing downwards), with the image's central
// resolution: a turn in place becomes an exact horizontal shift.
void RotationEstimator::BuildCylinderMap() {
  const auto& k = params_.camera;
  const double v_middle = 0.5 * (band_rows_.start + band_rows_.end - 1);
  const RayAngles edges = PixelRayAngles(
      camera_, camera_to_robot_,
      {{0.0, v_middle}, {params_.width - 1.0, v_middle}, {k.cx, double(band_rows_.start)},
       {k.cx, double(band_rows_.end - 1)}});
  const double azimuth_left = edges.azimuth_rad[0], azimuth_right = edges.azimuth_rad[1];
  const double elevation_top = edges.elevation_rad[2], elevation_bottom = edges.elevation_rad[3];
  cylinder_step_rad_ = 1.0 / k.fx;
  // Rows at half the vertical resolution: a turn moves content along the rows,
  // and the DFTs are twice as fast.
  const double elevation_step = kPhaseRowStep / k.fy;
  const int cols = static_cast<int>(std::floor((azimuth_left - azimuth_right) / cylinder_step_rad_)) + 1;
  const int rows = static_cast<int>(std::floor((elevation_top - elevation_bottom) / elevation_step)) + 1;
  if (cols < 16 || rows < 16) {
    throw InputError("", std::string(kOptionsField) + ".band_bottom_fraction",
                     "degenerate band: the cylindrical resampling is " + SizeText({cols, rows}));
  }
  cylinder_map_x_.create(rows, cols, CV_32F);
  cylinder_map_y_.create(rows, cols, CV_32F);
  const Eigen::Matrix3d robot_to_camera = camera_to_robot_.transpose();
  for (int r = 0; r < rows; ++r) {
    const double elevation = elevation_top - r * elevation_step;
    for (int c = 0; c < cols; ++c) {
      const double azimuth = azimuth_left - c * cylinder_step_rad_;
      const Eigen::Vector3d ray_robot(std::cos(elevation) * std::cos(azimuth),
                                      std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      const Eigen::Vector3d ray_camera = robot_to_camera * ray_robot;
      Eigen::Vector2d pixel(-1.0, -1.0);
      if (ray_camera.z() > 1e-6) pixel = camera_.Project(ray_camera);
      cylinder_map_x_.at<float>(r, c) = static_cast<float>(pixel.x());
      cylinder_map_y_.at<float>(r, c) = static_cast<float>(pixel.y());
    }
  }
}

RotationEstimate RotationEstimator::Estimate(const cv::Mat& before, const cv::Mat& after,
                                             const RotationHints& hints) const {
  if (before.empty()) throw InputError("", "before", "image is empty");
  if (after.empty()) throw InputError("", "after", "image is empty");
  if (before.size() != after.size()) {
    throw InputError("", "after", "image is " + SizeText(after.size()) + " but the before image is " +
                                      SizeText(before.size()));
  }
  const cv::Size expected(params_.width, params_.height);
  if (before.size() != expected) {
    throw InputError("", "before", "image is " + SizeText(before.size()) + " but the parameters of " +
                                       params_.robot + " say " + SizeText(expected));
  }
  ValidateHints(hints, params_.width);
  const cv::Mat grey_before = GreyImage(before, "before");
  const cv::Mat grey_after = GreyImage(after, "after");
  if (options_.method == RotationMethod::kPhase) return EstimateWithPhase(grey_before, grey_after, hints);
  return EstimateWithFeatures(grey_before, grey_after, hints);
}

RotationEstimator::MatchGeometry RotationEstimator::MatchAngles(const std::vector<cv::Point2d>& before,
                                                                const std::vector<cv::Point2d>& after,
                                                                const RotationHints& hints) const {
  MatchGeometry geometry;
  if (options_.shift_to_angle == ShiftToAngle::kLinear) {
    const double rad_per_px = DegToRad(params_.hfov_deg) / params_.width;
    for (size_t i = 0; i < before.size(); ++i) {
      geometry.yaw_rad.push_back((after[i].x - before[i].x) * rad_per_px);
      geometry.row_difference_px.push_back(after[i].y - before[i].y);
    }
    return geometry;
  }
  // A turn by yaw moves every ray's azimuth by -yaw and keeps its elevation.
  const RayAngles from = PixelRayAngles(camera_, camera_to_robot_, before);
  const RayAngles to = PixelRayAngles(camera_, camera_to_robot_, after);
  for (size_t i = 0; i < before.size(); ++i) {
    double range_m = RangeAtColumn(hints.before_range_m, before[i].x);
    // Below its column's floor boundary (by more than the boundary's own
    // blur), a feature is on the floor: its elevation gives its range.
    constexpr double kBelowBoundaryPx = 2.0;
    const double boundary_row = RangeAtColumn(hints.before_boundary_row_px, before[i].x);
    if (std::isfinite(boundary_row) && before[i].y > boundary_row + kBelowBoundaryPx && from.elevation_rad[i] < 0.0) {
      range_m = camera_height_m_ / std::tan(-from.elevation_rad[i]);
    }
    geometry.yaw_rad.push_back(TurnWithParallax(camera_xy_m_, from.azimuth_rad[i], to.azimuth_rad[i], range_m));
    geometry.row_difference_px.push_back(params_.camera.fy * (from.elevation_rad[i] - to.elevation_rad[i]));
  }
  return geometry;
}

RotationEstimate RotationEstimator::EstimateWithFeatures(const cv::Mat& grey_before, const cv::Mat& grey_after,
                                                         const RotationHints& hints) const {
  RotationEstimate estimate;
  cv::Range columns_before(0, params_.width), columns_after(0, params_.width);
  if (hints.predicted_yaw_rad) {
    const double fx = params_.camera.fx;
    const auto [b, a] = OverlapColumns(params_.width, *hints.predicted_yaw_rad * fx,
                                       DegToRad(options_.prediction_margin_deg) * fx);
    // A prediction that leaves almost no overlap is not trusted: search everything.
    if (b.size() >= 32 && a.size() >= 32) {
      columns_before = b;
      columns_after = a;
    }
  }
  const auto region = [&](const cv::Range& columns) {
    return cv::Rect(columns.start, band_rows_.start, columns.size(), band_rows_.size());
  };
  const cv::Ptr<cv::Feature2D> detector = MakeDetector(options_);
  const ImageFeatures before = DetectFeatures(*detector, grey_before, region(columns_before));
  const ImageFeatures after = DetectFeatures(*detector, grey_after, region(columns_after));
  estimate.keypoints_before = static_cast<int>(before.keypoints.size());
  estimate.keypoints_after = static_cast<int>(after.keypoints.size());
  if (before.keypoints.empty() || after.keypoints.empty()) {
    estimate.reason = "no features in the band of one image (plain or black view)";
    return estimate;
  }
  const bool surf = options_.method == RotationMethod::kSurf;
  const int norm = options_.method == RotationMethod::kSift || surf ? cv::NORM_L2 : cv::NORM_HAMMING;
  const std::vector<cv::DMatch> matches =
      RatioTestMatches(before, after, norm, options_.ratio_test, options_.cross_check, surf);
  estimate.matches = static_cast<int>(matches.size());

  std::vector<cv::Point2d> from, to;
  for (const cv::DMatch& m : matches) {
    from.emplace_back(before.keypoints[m.queryIdx].pt);
    to.emplace_back(after.keypoints[m.trainIdx].pt);
  }
  const MatchGeometry geometry = MatchAngles(from, to, hints);

  // Rotation-only consistency: same elevation, orientation and scale.
  std::vector<double> yaws, shifts;
  for (size_t i = 0; i < matches.size(); ++i) {
    const cv::KeyPoint& kb = before.keypoints[matches[i].queryIdx];
    const cv::KeyPoint& ka = after.keypoints[matches[i].trainIdx];
    const double scale_ratio = std::max(kb.size, ka.size) / std::max(1e-6f, std::min(kb.size, ka.size));
    if (std::abs(geometry.row_difference_px[i]) > options_.max_row_difference_px) continue;
    if (std::abs(WrapAngleDeg(ka.angle - kb.angle)) > options_.max_orientation_difference_deg) continue;
    if (scale_ratio > options_.max_scale_ratio) continue;
    yaws.push_back(geometry.yaw_rad[i]);
    shifts.push_back(to[i].x - from[i].x);
  }
  estimate.consistent = static_cast<int>(yaws.size());
  if (yaws.empty()) {
    estimate.reason = "no match is consistent with a turn in place";
    return estimate;
  }
  const RobustCentre centre = RobustMedian(yaws, options_.outlier_sigmas, DegToRad(0.1));
  std::vector<double> inlier_shifts;
  for (size_t i : centre.inliers) inlier_shifts.push_back(shifts[i]);
  estimate.yaw_rad = centre.median;
  estimate.spread_rad = centre.mad;
  estimate.inliers = static_cast<int>(centre.inliers.size());
  estimate.shift_px = MedianOfFinite(inlier_shifts);

  std::ostringstream reason;
  if (estimate.inliers < options_.min_inliers) {
    reason << estimate.inliers << " inliers (need " << options_.min_inliers << ")";
  } else if (estimate.spread_rad > DegToRad(options_.max_spread_deg)) {
    reason << "spread " << RadToDeg(estimate.spread_rad) << " deg (at most " << options_.max_spread_deg << ")";
  } else if (estimate.inliers < options_.min_inlier_fraction * estimate.consistent) {
    reason << estimate.inliers << " of " << estimate.consistent << " consistent matches agree (need "
           << options_.min_inlier_fraction * 100.0 << " %)";
  }
  estimate.reason = reason.str();
  estimate.ok = estimate.reason.empty();
  return estimate;
}

cv::Mat RotationEstimator::PhaseBand(const cv::Mat& grey) const {
  cv::Mat band;
  if (options_.shift_to_angle == ShiftToAngle::kCameraModel) {
    cv::remap(grey, band, cylinder_map_x_, cylinder_map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  } else {
    cv::resize(grey.rowRange(band_rows_), band, phase_window_.size(), 0.0, 0.0, cv::INTER_AREA);
  }
  cv::Mat band_float;
  band.convertTo(band_float, CV_32F);
  // High-pass along the rows only: what does not vary along a row carries no
  // information on a turn, and it is what unrelated views share: shading,
  // vignetting (fixed in the image, so it correlates at zero shift), skirting
  // boards and the floor line.
  const double sigma = options_.phase_highpass_sigma_px;
  const int kernel = 2 * static_cast<int>(std::ceil(3.0 * sigma)) + 1;
  cv::Mat low;
  cv::GaussianBlur(band_float, low, cv::Size(kernel, 1), sigma, 0.0, cv::BORDER_REFLECT);
  return band_float - low;
}

RotationEstimate RotationEstimator::EstimateWithPhase(const cv::Mat& grey_before, const cv::Mat& grey_after,
                                                      const RotationHints& hints) const {
  RotationEstimate estimate;
  const cv::Mat before = PhaseBand(grey_before);
  const cv::Mat after = PhaseBand(grey_after);
  cv::Scalar mean, deviation_before, deviation_after;
  cv::meanStdDev(before, mean, deviation_before);
  cv::meanStdDev(after, mean, deviation_after);
  // A flat band has no phase to correlate (and would divide by a zero spectrum).
  constexpr double kMinDeviation = 1.0;  // 8-bit grey levels
  if (deviation_before[0] < kMinDeviation || deviation_after[0] < kMinDeviation) {
    estimate.reason = "the band of one image is flat (plain or black view)";
    return estimate;
  }
  double response = 0.0;
  const cv::Point2d shift = cv::phaseCorrelate(WindowedAndPadded(before, phase_window_),
                                               WindowedAndPadded(after, phase_window_),
                                               cv::noArray(), &response);
  estimate.response = response;
  estimate.shift_px = shift.x;
  estimate.correlation = OverlapCorrelation(before, after, shift.x);
  if (options_.shift_to_angle == ShiftToAngle::kCameraModel) {
    // One global shift: correct it as a match centred on the overlap, at the
    // range whose parallax the shift carries (OverlapEffectiveRange).
    const double yaw = shift.x * cylinder_step_rad_;
    const double range_m =
        hints.before_range_m.empty()
            ? std::numeric_limits<double>::quiet_NaN()
            : OverlapEffectiveRange(hints.before_range_m, ColumnEdgeEnergy(grey_before.rowRange(band_rows_)),
                                    shift.x);
    estimate.yaw_rad = TurnWithParallax(camera_xy_m_, 0.5 * yaw, -0.5 * yaw, range_m);
  } else {
    estimate.yaw_rad = shift.x * DegToRad(params_.hfov_deg) / params_.width;
  }
  std::ostringstream reason;
  if (!(response >= options_.min_phase_response)) {
    reason << "phase correlation response " << response << " (need " << options_.min_phase_response << ")";
  } else if (!(estimate.correlation >= options_.min_phase_correlation)) {
    reason << "the bands correlate " << estimate.correlation << " at the shift found (need "
           << options_.min_phase_correlation << ")";
  } else if (std::abs(shift.y) * kPhaseRowStep > options_.max_row_difference_px) {
    reason << "vertical shift " << shift.y * kPhaseRowStep << " px (at most " << options_.max_row_difference_px
           << ")";
  }
  estimate.reason = reason.str();
  estimate.ok = estimate.reason.empty();
  return estimate;
}

RotationEstimate EstimateRotation(const RobotParams& params, Head head, const cv::Mat& before,
                                  const cv::Mat& after, const RotationOptions& options,
                                  const RotationHints& hints) {
  return RotationEstimator(params, head, options).Estimate(before, after, hints);
}

}  // namespace rovio
