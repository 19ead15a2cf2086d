#include "core/camera_model.h"

#include <opencv2/calib3d.hpp>

#include <cmath>

namespace rovio {

CameraModel::CameraModel(const CameraIntrinsics& intrinsics, int width, int height)
    : k_(intrinsics), width_(width), height_(height) {}

bool CameraModel::has_distortion() const {
  for (double c : k_.distortion) {
    if (c != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& p) const {
  const auto& d = k_.distortion;  // k1 k2 p1 p2 k3
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x),
          y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y};
}

Eigen::Vector2d CameraModel::Project(const Eigen::Vector3d& point_camera) const {
  const Eigen::Vector2d distorted = Distort(point_camera.head<2>() / point_camera.z());
  return {k_.fx * distorted.x() + k_.cx, k_.fy * distorted.y() + k_.cy};
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& pixel) const {
  const std::vector<cv::Point2d> out = UndistortMany({cv::Point2d(pixel.x(), pixel.y())});
  return {out[0].x, out[0].y};
}

std::vector<cv::Point2d> CameraModel::UndistortMany(const std::vector<cv::Point2d>& pixels) const {
  std::vector<cv::Point2d> normalized(pixels.size());
  if (pixels.empty()) return normalized;
  const auto& d = k_.distortion;  // k1 k2 p1 p2 k3
  std::vector<size_t> unconverged;
  for (size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d target((pixels[i].x - k_.cx) / k_.fx, (pixels[i].y - k_.cy) / k_.fy);
    if (!has_distortion()) {
      normalized[i] = {target.x(), target.y()};
      continue;
    }
    // Newton's method on Distort(p) = target with the model's analytic Jacobian:
    // quadratic convergence, where OpenCV's fixed-point iteration needs many
    // more steps (and leaves ~0.1 px at a Rovio lens's corners with its default 5).
    Eigen::Vector2d p = target;
    bool converged = false;
    for (int iteration = 0; iteration < 20 && !converged; ++iteration) {
      const double x = p.x(), y = p.y(), r2 = x * x + y * y;
      const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
      const double dradial = d[0] + r2 * (2.0 * d[1] + 3.0 * r2 * d[4]);  // d radial / d r2
      Eigen::Matrix2d J;
      J(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * d[2] * y + 6.0 * d[3] * x;
      J(0, 1) = 2.0 * x * y * dradial + 2.0 * d[2] * x + 2.0 * d[3] * y;
      J(1, 0) = 2.0 * x * y * dradial + 2.0 * d[2] * x + 2.0 * d[3] * y;
      J(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * d[2] * y + 2.0 * d[3] * x;
      const Eigen::Vector2d residual = Distort(p) - target;
      p -= J.inverse() * residual;
      converged = residual.norm() * std::max(k_.fx, k_.fy) < 1e-12;
    }
    if (!converged || !p.allFinite()) unconverged.push_back(i);
    normalized[i] = {p.x(), p.y()};
  }
  if (!unconverged.empty()) {
    // Far outside the lens's well-behaved range: let OpenCV iterate from scratch.
    std::vector<cv::Point2d> hard, solved;
    for (size_t i : unconverged) hard.push_back(pixels[i]);
    cv::undistortPoints(hard, solved, CameraMatrix(), DistortionCoeffs(), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-14));
    for (size_t k = 0; k < unconverged.size(); ++k) normalized[unconverged[k]] = solved[k];
  }
  return normalized;
}

cv::Matx33d CameraModel::CameraMatrix() const {
  return {k_.fx, 0.0, k_.cx, 0.0, k_.fy, k_.cy, 0.0, 0.0, 1.0};
}

cv::Mat CameraModel::DistortionCoeffs() const {
  cv::Mat coeffs(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) coeffs.at<double>(0, i) = k_.distortion[i];
  return coeffs;
}

Eigen::Isometry3d CameraToRobot(const HeadPose& head) {
  // At zero angles the optical axis (camera z) is robot x, camera x is robot -y
  // and camera y (down) is robot -z.
  Eigen::Matrix3d axes;
  axes << 0, 0, 1,  //
      -1, 0, 0,     //
      0, -1, 0;
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(DegToRad(head.yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(DegToRad(head.pitch_deg), Eigen::Vector3d::UnitY()).toRotationMatrix() *
      axes * Eigen::AngleAxisd(DegToRad(head.roll_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = rotation;
  transform.translation() = Eigen::Vector3d(head.forward_m, head.lateral_m, head.height_m);
  return transform;
}

Eigen::Isometry3d RobotToWorld(const Pose2D& pose) {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.linear() = Eigen::AngleAxisd(pose.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  transform.translation() = Eigen::Vector3d(pose.x_m, pose.y_m, 0.0);
  return transform;
}

double FlatFloorRow(double fy, double cy, const HeadPose& head, double distance_m) {
  return cy + fy * std::tan(std::atan2(head.height_m, distance_m) - DegToRad(head.pitch_deg));
}

}  // namespace rovio
