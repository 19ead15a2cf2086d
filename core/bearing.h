#pragma once

// Bearing of an image column: the horizontal angle, in the robot frame, of what
// the column sees, counter-clockwise positive (columns left of the image centre
// have positive bearings). Three models, selectable by BearingMode:
//
//  - kExact:  the azimuth atan2(r_y, r_x) of the ray r through pixel (u, v),
//             undistorted with the camera model and turned by the head pose. It
//             depends slightly on the row v (pitch and lens distortion).
//  - kLinear: the first paper's (u - cx) * hfov / width, sign flipped so that
//             left is positive.
//  - kSine:   the second paper's equation 1, pixel = 316 + 316 sin(x / 48.5 * 90)
//             for a 632-px image, generalised to the image width and hfov (so
//             that the image edges map to +-hfov/2) and inverted.
//
// docs/ranging.md gives the equations.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/robot_params.h"

namespace rovio {

enum class BearingMode { kExact, kLinear, kSine };

const char* BearingModeName(BearingMode mode);  // "exact" / "linear" / "sine"
// Throws InputError(file, field, ...) for an unknown name.
BearingMode ParseBearingMode(const std::string& name, const std::string& file, const std::string& field);

// Rays of one head's camera in the robot frame: from the camera centre through
// a pixel (lens undistorted). Shared by the bearing and ranging models.
class HeadRays {
 public:
  HeadRays(const RobotParams& params, Head head);

  // Direction (not normalised) of the ray through pixel (u, v), robot frame.
  Eigen::Vector3d RayRobot(double u, double v) const;
  // Many pixels at once (one undistortion call).
  std::vector<Eigen::Vector3d> RaysRobot(const std::vector<cv::Point2d>& pixels) const;

  const CameraModel& camera() const { return camera_; }
  const HeadPose& head() const { return head_; }
  // Camera centre in the robot frame.
  Eigen::Vector3d centre_robot() const { return camera_to_robot_.translation(); }
  const Eigen::Isometry3d& camera_to_robot() const { return camera_to_robot_; }

 private:
  CameraModel camera_;
  HeadPose head_;
  Eigen::Isometry3d camera_to_robot_;
};

// The linear model: -(u - cx) * hfov / width (radians).
double LinearBearingRad(double u, double cx, int width, double hfov_rad);

// The sine model. With c = (width - 1) / 2 the image centre and s = width / 2
// (so that the outer pixel edges, u = -0.5 and u = width - 0.5, are the ends):
//   u = c - s * sin(pi * bearing / hfov)        (paper's equation 1, generalised)
//   bearing = hfov / pi * asin((c - u) / s)     (its inverse)
// NaN outside the image (|c - u| > s) or outside +-hfov/2.
double SineBearingRad(double u, int width, double hfov_rad);
double SineColumnOfBearing(double bearing_rad, int width, double hfov_rad);

class BearingModel {
 public:
  // Uses params.hfov_deg for kLinear and kSine (InputError unless in (0, 180)).
  BearingModel(const RobotParams& params, Head head, BearingMode mode);

  // Bearing (radians, counter-clockwise) of pixel (u, v). Only kExact uses v;
  // kExact with a NaN v takes the principal row cy.
  double BearingRad(double u, double v) const;
  // One bearing per column u = 0 .. width-1, at that column's row (NaN rows:
  // the principal row cy). rows_px must have `width` entries (InputError).
  std::vector<double> ColumnBearingsRad(const std::vector<double>& rows_px) const;

  BearingMode mode() const { return mode_; }
  double hfov_rad() const { return hfov_rad_; }

 private:
  HeadRays rays_;
  BearingMode mode_;
  double hfov_rad_;
};

// Throws InputError(file "", field `name`) unless rows has `width` entries.
void CheckColumnCount(const std::vector<double>& rows, int width, const char* name);

}  // namespace rovio
