#include "core/camera_model.h"

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <cmath>

namespace rovio {
namespace {

// A strongly distorted lens like the Rovio's (barrel, small tangential terms).
CameraIntrinsics RovioLikeIntrinsics() {
  CameraIntrinsics k;
  k.fx = 620.0;
  k.fy = 615.0;
  k.cx = 322.5;
  k.cy = 238.7;
  k.distortion = {-0.28, 0.09, 0.001, -0.0008, -0.01};
  return k;
}

CameraIntrinsics PinholeIntrinsics(double fx, double fy, double cx, double cy) {
  CameraIntrinsics k;
  k.fx = fx;
  k.fy = fy;
  k.cx = cx;
  k.cy = cy;
  return k;
}

// Angle below the horizontal of a robot-frame direction.
double DepressionRad(const Eigen::Vector3d& d) { return std::atan2(-d.z(), d.head<2>().norm()); }

// Robot-frame direction of the ray through `pixel`.
Eigen::Vector3d RayInRobot(const CameraModel& model, const HeadPose& head,
                           const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d n = model.Undistort(pixel);
  return CameraToRobot(head).linear() * Eigen::Vector3d(n.x(), n.y(), 1.0);
}

TEST(CameraModelTest, UndistortThenProjectOverWholeImage) {
  const CameraModel model(RovioLikeIntrinsics(), 640, 480);
  ASSERT_TRUE(model.has_distortion());
  double worst = 0.0;
  for (double v = 0.0; v <= 479.0; v += 479.0 / 40.0) {
    for (double u = 0.0; u <= 639.0; u += 639.0 / 50.0) {
      const Eigen::Vector2d pixel(u, v);
      const Eigen::Vector2d n = model.Undistort(pixel);
      const Eigen::Vector2d back = model.Project(Eigen::Vector3d(n.x(), n.y(), 1.0));
      worst = std::max(worst, (back - pixel).norm());
    }
  }
  EXPECT_LT(worst, 1e-9) << "worst round-trip error " << worst << " px";
}

TEST(CameraModelTest, ProjectThenUndistortAndScaleInvariance) {
  const CameraModel model(RovioLikeIntrinsics(), 640, 480);
  for (double x = -0.5; x <= 0.5; x += 0.125) {
    for (double y = -0.38; y <= 0.38; y += 0.095) {
      // A point at depth 2.5 m: projection depends only on x/z, y/z.
      const Eigen::Vector2d pixel = model.Project(Eigen::Vector3d(2.5 * x, 2.5 * y, 2.5));
      const Eigen::Vector2d n = model.Undistort(pixel);
      EXPECT_NEAR(n.x(), x, 1e-11);
      EXPECT_NEAR(n.y(), y, 1e-11);
    }
  }
}

TEST(CameraModelTest, ProjectMatchesOpenCV) {
  const CameraModel model(RovioLikeIntrinsics(), 640, 480);
  const std::vector<cv::Point3d> points = {{0.0, 0.0, 1.0}, {0.3, -0.2, 1.0}, {-0.45, 0.35, 2.0},
                                           {0.6, 0.4, 1.5}};
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), model.CameraMatrix(),
                    model.DistortionCoeffs(), expected);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d p = model.Project(Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
    EXPECT_NEAR(p.x(), expected[i].x, 1e-9);
    EXPECT_NEAR(p.y(), expected[i].y, 1e-9);
  }
}

TEST(CameraModelTest, PinholeUndistortIsExact) {
  const CameraModel model(PinholeIntrinsics(700.0, 690.0, 320.0, 240.0), 640, 480);
  EXPECT_FALSE(model.has_distortion());
  const Eigen::Vector2d n = model.Undistort({390.0, 171.0});
  EXPECT_DOUBLE_EQ(n.x(), 70.0 / 700.0);
  EXPECT_DOUBLE_EQ(n.y(), -69.0 / 690.0);
  EXPECT_TRUE(model.UndistortMany({}).empty());
}

TEST(CameraModelTest, UndistortManyMatchesUndistort) {
  const CameraModel model(RovioLikeIntrinsics(), 640, 480);
  const std::vector<cv::Point2d> pixels = {{0, 0}, {639, 479}, {322.5, 238.7}, {100, 400}};
  const std::vector<cv::Point2d> many = model.UndistortMany(pixels);
  ASSERT_EQ(many.size(), pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector2d one = model.Undistort({pixels[i].x, pixels[i].y});
    EXPECT_EQ(many[i].x, one.x());
    EXPECT_EQ(many[i].y, one.y());
  }
}

TEST(CameraModelTest, DistortionCoeffsLayout) {
  const CameraModel model(RovioLikeIntrinsics(), 640, 480);
  const cv::Mat d = model.DistortionCoeffs();
  ASSERT_EQ(d.rows, 1);
  ASSERT_EQ(d.cols, 5);
  EXPECT_EQ(d.type(), CV_64F);
  EXPECT_EQ(d.at<double>(0, 0), -0.28);
  EXPECT_EQ(d.at<double>(0, 4), -0.01);
  const cv::Matx33d k = model.CameraMatrix();
  EXPECT_EQ(k(0, 0), 620.0);
  EXPECT_EQ(k(1, 1), 615.0);
  EXPECT_EQ(k(0, 2), 322.5);
  EXPECT_EQ(k(1, 2), 238.7);
  EXPECT_EQ(k(2, 2), 1.0);
  EXPECT_EQ(k(1, 0), 0.0);
}

TEST(CameraToRobotTest, PrincipalRayIsDepressedByPitch) {
  const CameraModel model(PinholeIntrinsics(700.0, 700.0, 320.0, 240.0), 640, 480);
  for (double pitch_deg : {-20.0, 0.0, 10.0, 33.0}) {
    HeadPose head;
    head.height_m = 0.1;
    head.pitch_deg = pitch_deg;
    const Eigen::Vector3d d = RayInRobot(model, head, {320.0, 240.0});
    EXPECT_NEAR(d.y(), 0.0, 1e-15);
    EXPECT_NEAR(DepressionRad(d), DegToRad(pitch_deg), 1e-12) << pitch_deg;
    EXPECT_GT(d.x(), 0.0);
  }
}

TEST(CameraToRobotTest, RayBelowCentreIsDepressedByPitchPlusAngle) {
  const double fy = 700.0, cy = 240.0;
  const CameraModel model(PinholeIntrinsics(710.0, fy, 320.0, cy), 640, 480);
  HeadPose head;
  head.height_m = 0.0889;
  head.pitch_deg = 12.0;
  for (double a_deg : {-15.0, -4.0, 7.5, 16.0}) {
    const double a = DegToRad(a_deg);
    const Eigen::Vector3d d = RayInRobot(model, head, {320.0, cy + fy * std::tan(a)});
    EXPECT_NEAR(d.y(), 0.0, 1e-15);
    EXPECT_NEAR(DepressionRad(d), DegToRad(12.0) + a, 1e-12) << a_deg;
  }
}

TEST(CameraToRobotTest, PixelOneFocalLengthRightIs45DegreesRight) {
  const double fx = 650.0, cx = 318.0;
  const CameraModel model(PinholeIntrinsics(fx, 640.0, cx, 241.0), 640, 480);
  HeadPose head;
  head.height_m = 0.1;
  const Eigen::Vector3d d = RayInRobot(model, head, {cx + fx, 241.0});
  EXPECT_NEAR(d.z(), 0.0, 1e-15);
  EXPECT_LT(d.y(), 0.0);  // right of the robot is negative y
  EXPECT_NEAR(std::atan2(d.y(), d.x()), DegToRad(-45.0), 1e-12);
}

TEST(CameraToRobotTest, AxesAtZeroAngles) {
  const Eigen::Matrix3d r = CameraToRobot(HeadPose{0.1, 0.0, 0.0, 0.0, 0.0, 0.0}).linear();
  EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d(0, -1, 0)));  // camera x (right) = robot -y
  EXPECT_TRUE(r.col(1).isApprox(Eigen::Vector3d(0, 0, -1)));  // camera y (down) = robot -z
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(1, 0, 0)));   // optical axis = robot x
  EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
}

TEST(CameraToRobotTest, YawLooksLeft) {
  HeadPose head;
  head.height_m = 0.1;
  head.yaw_deg = 30.0;
  const Eigen::Vector3d axis = CameraToRobot(head).linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(axis.x(), std::cos(DegToRad(30.0)), 1e-15);
  EXPECT_NEAR(axis.y(), std::sin(DegToRad(30.0)), 1e-15);
  EXPECT_NEAR(axis.z(), 0.0, 1e-15);
}

TEST(CameraToRobotTest, RollTurnsCameraClockwiseSeenFromBehind) {
  // Seen from behind, robot -y is to the right and +z up. Turning clockwise by r
  // moves the camera's "right" axis from (0, -1, 0) towards "down" (0, 0, -1)
  // and its "down" axis from (0, 0, -1) towards "left" (0, 1, 0).
  HeadPose head;
  head.height_m = 0.1;
  head.roll_deg = 20.0;
  const Eigen::Matrix3d r = CameraToRobot(head).linear();
  const double c = std::cos(DegToRad(20.0)), s = std::sin(DegToRad(20.0));
  EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d(0, -c, -s), 1e-14));
  EXPECT_TRUE(r.col(1).isApprox(Eigen::Vector3d(0, s, -c), 1e-14));
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(1, 0, 0), 1e-14));  // roll keeps the axis
}

TEST(CameraToRobotTest, OffsetsAreTheTranslation) {
  HeadPose head;
  head.height_m = 0.0889;
  head.pitch_deg = 10.0;
  head.forward_m = 0.052;
  head.lateral_m = -0.013;
  const Eigen::Isometry3d t = CameraToRobot(head);
  EXPECT_EQ(t.translation(), Eigen::Vector3d(0.052, -0.013, 0.0889));
  // The camera centre itself lands there.
  EXPECT_TRUE((t * Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(0.052, -0.013, 0.0889)));
}

TEST(RobotToWorldTest, Yaw90MapsRobotXToWorldY) {
  const Eigen::Isometry3d t = RobotToWorld(Pose2D{2.0, 3.0, DegToRad(90.0)});
  const Eigen::Vector3d x_axis = t.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_axis.x(), 0.0, 1e-15);
  EXPECT_NEAR(x_axis.y(), 1.0, 1e-15);
  EXPECT_NEAR(x_axis.z(), 0.0, 1e-15);
  // A point 1 m ahead of the robot and its left neighbour.
  EXPECT_TRUE((t * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(2, 4, 0), 1e-14));
  EXPECT_TRUE((t * Eigen::Vector3d(0, 1, 0)).isApprox(Eigen::Vector3d(1, 3, 0), 1e-14));
  EXPECT_TRUE((t * Eigen::Vector3d(0, 0, 0.5)).isApprox(Eigen::Vector3d(2, 3, 0.5), 1e-14));
}

TEST(FlatFloorRowTest, HandComputedValue) {
  HeadPose head;
  head.height_m = 0.0889;
  head.pitch_deg = 10.0;
  const double fy = 700.0, cy = 240.0, d = 1.0;
  // The floor point is atan(h/d) below the horizontal, the optical axis 10 deg;
  // it appears tan(difference) focal lengths below the centre row.
  const double expected = cy + fy * std::tan(std::atan(0.0889 / 1.0) - 10.0 * kPi / 180.0);
  EXPECT_NEAR(FlatFloorRow(fy, cy, head, d), expected, 1e-9);
  EXPECT_NEAR(FlatFloorRow(fy, cy, head, d), 179.7456290037344, 1e-9);  // from Python
}

TEST(FlatFloorRowTest, AgreesWithProjectingTheFloorPoint) {
  const CameraModel model(PinholeIntrinsics(690.0, 700.0, 320.0, 240.0), 640, 480);
  HeadPose head;
  head.height_m = 0.0889;
  head.pitch_deg = 14.0;
  head.forward_m = 0.05;
  head.lateral_m = 0.02;
  for (double d : {0.3, 0.8, 2.0, 6.0}) {
    // Floor point straight ahead of the camera centre at horizontal distance d.
    const Eigen::Vector3d floor_robot(head.forward_m + d, head.lateral_m, 0.0);
    const Eigen::Vector3d in_camera = CameraToRobot(head).inverse() * floor_robot;
    const Eigen::Vector2d pixel = model.Project(in_camera);
    EXPECT_NEAR(pixel.x(), 320.0, 1e-9);
    EXPECT_NEAR(FlatFloorRow(700.0, 240.0, head, d), pixel.y(), 1e-9) << d;
  }
}

TEST(AngleTest, Conversions) {
  EXPECT_DOUBLE_EQ(DegToRad(180.0), kPi);
  EXPECT_DOUBLE_EQ(RadToDeg(kPi / 2.0), 90.0);
}

}  // namespace
}  // namespace rovio
