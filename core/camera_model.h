#pragma once

// The Rovio camera: an OpenCV pinhole with radial/tangential distortion, mounted
// on a head pose in the robot frame. Camera frame is OpenCV's (x right, y down,
// z forward); robot frame x forward, y left, z up; world frame the same axes
// with the robot at (x_m, y_m) turned by yaw (counter-clockwise).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <vector>

#include "core/robot_params.h"

namespace rovio {

constexpr double kPi = 3.14159265358979323846;
inline double DegToRad(double deg) { return deg * kPi / 180.0; }
inline double RadToDeg(double rad) { return rad * 180.0 / kPi; }

struct Pose2D {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

class CameraModel {
 public:
  CameraModel(const CameraIntrinsics& intrinsics, int width, int height);

  int width() const { return width_; }
  int height() const { return height_; }
  const CameraIntrinsics& intrinsics() const { return k_; }
  bool has_distortion() const;

  // Normalised undistorted (x/z, y/z) -> normalised distorted, OpenCV's model.
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  // Camera-frame point (z > 0) -> pixel.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_camera) const;
  // Pixel -> normalised undistorted coordinates (the ray is (x, y, 1)).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& pixel) const;
  // Many pixels at once: Newton iterations to 1e-12 px (OpenCV for any that fail).
  std::vector<cv::Point2d> UndistortMany(const std::vector<cv::Point2d>& pixels) const;

  cv::Matx33d CameraMatrix() const;
  cv::Mat DistortionCoeffs() const;  // 1x5 CV_64F

 private:
  CameraIntrinsics k_;
  int width_;
  int height_;
};

// Camera -> robot rigid transform of one head: p_robot = T * p_camera.
Eigen::Isometry3d CameraToRobot(const HeadPose& head);
// Robot -> world rigid transform of a pose on the floor.
Eigen::Isometry3d RobotToWorld(const Pose2D& pose);

// Row of the image where a point on the floor straight ahead at horizontal
// distance `distance_m` from the camera appears, for an undistorted camera with
// no roll or yaw: v = cy + fy * tan(atan(h / d) - pitch). The flat-floor model.
double FlatFloorRow(double fy, double cy, const HeadPose& head, double distance_m);

}  // namespace rovio
