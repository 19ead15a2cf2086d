#include "core/bearing.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

const char* BearingModeName(BearingMode mode) {
  switch (mode) {
    case BearingMode::kExact:
      return "exact";
    case BearingMode::kLinear:
      return "linear";
    case BearingMode::kSine:
      return "sine";
  }
  return "?";
}

BearingMode ParseBearingMode(const std::string& name, const std::string& file, const std::string& field) {
  for (BearingMode mode : {BearingMode::kExact, BearingMode::kLinear, BearingMode::kSine}) {
    if (name == BearingModeName(mode)) return mode;
  }
  throw InputError(file, field, "unknown value \"" + name + "\" (expected exact|linear|sine)");
}

void CheckColumnCount(const std::vector<double>& rows, int width, const char* name) {
  if (static_cast<int>(rows.size()) != width) {
    throw InputError("", name,
                     "has " + std::to_string(rows.size()) + " columns, the image is " + std::to_string(width) + " wide");
  }
}

HeadRays::HeadRays(const RobotParams& params, Head head)
    : camera_(params.camera, params.width, params.height),
      head_(params.head(head)),
      camera_to_robot_(CameraToRobot(params.head(head))) {}

Eigen::Vector3d HeadRays::RayRobot(double u, double v) const {
  const Eigen::Vector2d n = camera_.Undistort(Eigen::Vector2d(u, v));
  return camera_to_robot_.linear() * Eigen::Vector3d(n.x(), n.y(), 1.0);
}

std::vector<Eigen::Vector3d> HeadRays::RaysRobot(const std::vector<cv::Point2d>& pixels) const {
  const std::vector<cv::Point2d> normalized = camera_.UndistortMany(pixels);
  std::vector<Eigen::Vector3d> rays(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    rays[i] = camera_to_robot_.linear() * Eigen::Vector3d(normalized[i].x, normalized[i].y, 1.0);
  }
  return rays;
}

double LinearBearingRad(double u, double cx, int width, double hfov_rad) {
  return -(u - cx) * hfov_rad / width;
}

double SineBearingRad(double u, int width, double hfov_rad) {
  const double centre = 0.5 * (width - 1), half = 0.5 * width;
  const double s = (centre - u) / half;
  if (!(std::abs(s) <= 1.0)) return kNaN;
  return hfov_rad / kPi * std::asin(s);
}

double SineColumnOfBearing(double bearing_rad, int width, double hfov_rad) {
  if (!(std::abs(bearing_rad) <= 0.5 * hfov_rad)) return kNaN;
  const double centre = 0.5 * (width - 1), half = 0.5 * width;
  return centre - half * std::sin(kPi * bearing_rad / hfov_rad);
}

BearingModel::BearingModel(const RobotParams& params, Head head, BearingMode mode)
    : rays_(params, head), mode_(mode), hfov_rad_(DegToRad(params.hfov_deg)) {
  if (mode != BearingMode::kExact && !(params.hfov_deg > 0.0 && params.hfov_deg < 180.0)) {
    throw InputError("", "hfov_deg", std::string("must be in (0, 180) for the ") + BearingModeName(mode) +
                                         " bearing model, got " + std::to_string(params.hfov_deg));
  }
}

double BearingModel::BearingRad(double u, double v) const {
  const CameraModel& camera = rays_.camera();
  switch (mode_) {
    case BearingMode::kLinear:
      return LinearBearingRad(u, camera.intrinsics().cx, camera.width(), hfov_rad_);
    case BearingMode::kSine:
      return SineBearingRad(u, camera.width(), hfov_rad_);
    case BearingMode::kExact:
      break;
  }
  const Eigen::Vector3d ray = rays_.RayRobot(u, std::isfinite(v) ? v : camera.intrinsics().cy);
  return std::atan2(ray.y(), ray.x());
}

std::vector<double> BearingModel::ColumnBearingsRad(const std::vector<double>& rows_px) const {
  const CameraModel& camera = rays_.camera();
  CheckColumnCount(rows_px, camera.width(), "rows_px");
  std::vector<double> bearings(rows_px.size());
  if (mode_ != BearingMode::kExact) {
    for (size_t u = 0; u < rows_px.size(); ++u) bearings[u] = BearingRad(static_cast<double>(u), rows_px[u]);
    return bearings;
  }
  std::vector<cv::Point2d> pixels(rows_px.size());
  for (size_t u = 0; u < rows_px.size(); ++u) {
    pixels[u] = {static_cast<double>(u), std::isfinite(rows_px[u]) ? rows_px[u] : camera.intrinsics().cy};
  }
  const std::vector<Eigen::Vector3d> rays = rays_.RaysRobot(pixels);
  for (size_t u = 0; u < rays.size(); ++u) bearings[u] = std::atan2(rays[u].y(), rays[u].x());
  return bearings;
}

}  // namespace rovio
