#pragma once

// Yaw change of the robot between two frames taken while it turns in place (the
// second paper, section III; the first paper's SURF median shift). Feature
// methods (SIFT, ORB, AKAZE, upright SURF) match keypoints in a horizontal band
// of both images, keep the matches a pure rotation can explain (same row, same
// orientation, same scale) and take the median of the per-match angles; phase
// correlation finds one global shift of the band. docs/rotation.md.
//
// Sign: a counter-clockwise turn (positive yaw, to the left) moves the image
// content to the right (u grows). The estimate is the robot's yaw change from
// `before` to `after`, radians, counter-clockwise positive.

#include <opencv2/core.hpp>

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/robot_params.h"

namespace rovio {

// kSurf: upright SURF (core/surf.h), the first paper's features.
enum class RotationMethod { kSift, kOrb, kAkaze, kPhase, kSurf };

// How an image shift becomes an angle.
enum class ShiftToAngle {
  // Exact: per match, the difference of the azimuths (robot frame) of the two
  // pixels' undistorted rays; phase correlation runs on a cylindrical
  // (azimuth x elevation) resampling of the band, where a turn is a pure shift.
  kCameraModel,
  // The papers' rule: angle = shift_px * hfov / width.
  kLinear,
};

const char* RotationMethodName(RotationMethod method);  // "sift", "orb", "akaze", "phase", "surf"
RotationMethod ParseRotationMethod(const std::string& name, const std::string& file,
                                   const std::string& field);

struct RotationOptions {
  RotationMethod method = RotationMethod::kSift;
  ShiftToAngle shift_to_angle = ShiftToAngle::kCameraModel;

  // Rows searched, as fractions of the image height from the top: the band
  // [band_top_fraction, band_bottom_fraction). The bottom of a Rovio view is
  // carpet (a repetitive texture seen at parallax-prone short range), so the
  // default keeps the upper 45 %: walls, furniture and the far floor line.
  double band_top_fraction = 0.0;
  double band_bottom_fraction = 0.45;

  // Feature detection: few, strong features (the paper's "very high threshold").
  int max_features = 500;                 // SIFT, ORB and SURF keep at most this many per image
  double sift_contrast_threshold = 0.04;  // cv::SIFT (OpenCV's default)
  int orb_fast_threshold = 10;            // cv::ORB (OpenCV: 20)
  double akaze_threshold = 0.0005;        // cv::AKAZE detector response (OpenCV: 0.001)
  double surf_hessian_threshold = 0.0001; // U-SURF determinant, grey in [0, 1] (SurfOptions: 0.0004)

  // Matching: Lowe's ratio test, optionally mutual best matches.
  double ratio_test = 0.75;  // best distance < ratio * second best
  bool cross_check = true;

  // Rotation-only consistency filter. Under a pure turn a feature keeps its
  // elevation (with the camera model: the robot-frame elevation of its ray,
  // compared as fy * difference; linear: the row), its orientation and its scale.
  double max_row_difference_px = 4.0;
  double max_orientation_difference_deg = 12.0;
  double max_scale_ratio = 1.3;
  // Matches whose angle is more than this many robust sigmas (1.4826 MAD) from
  // the median are dropped before the final median (at least 0.1 deg away).
  double outlier_sigmas = 3.0;

  // With a predicted turn (the commanded angle), feature methods search only the
  // columns of each image that can overlap, widened by this margin.
  double prediction_margin_deg = 10.0;

  // Confidence: `ok` when these hold.
  int min_inliers = 8;           // feature methods
  double max_spread_deg = 0.5;   // feature methods: MAD of the inliers' angles
  double min_inlier_fraction = 0.3;  // feature methods: inliers / consistent matches
  double min_phase_response = 0.08;  // phase correlation peak (cv::phaseCorrelate)
  // Phase: normalised cross-correlation of the two (high-passed) bands where
  // they overlap at the shift found; rejects peaks that unrelated views give.
  double min_phase_correlation = 0.6;
  double phase_highpass_sigma_px = 8.0;  // Gaussian removed from the band before correlating
};

struct RotationEstimate {
  double yaw_rad = std::numeric_limits<double>::quiet_NaN();  // NaN when nothing was measured
  bool ok = false;
  double shift_px = std::numeric_limits<double>::quiet_NaN();  // median u_after - u_before
  // Feature methods.
  int keypoints_before = 0;
  int keypoints_after = 0;
  int matches = 0;     // after the ratio test (and cross-check)
  int consistent = 0;  // after the rotation-only filter
  int inliers = 0;     // within outlier_sigmas of the median
  double spread_rad = std::numeric_limits<double>::quiet_NaN();  // MAD of the inliers' angles
  // Phase correlation.
  double response = std::numeric_limits<double>::quiet_NaN();     // cv::phaseCorrelate peak
  double correlation = std::numeric_limits<double>::quiet_NaN();  // of the overlapping bands
  std::string reason;  // why `ok` is false ("" when ok)
};

// What the caller may know about a pair besides the images.
struct RotationHints {
  // The commanded turn. Feature methods then search only the columns of each
  // image that can overlap (the paper's speed-up). Never used as a prior on the
  // answer, so a lost turn still reads as ~0.
  std::optional<double> predicted_yaw_rad;
  // Horizontal range (metres) from the camera centre to what each column of the
  // `before` image sees (e.g. the ranging of its floor boundary), NaN where
  // unknown; empty for none. With the camera model, each match's angle is then
  // corrected for the parallax of the camera's offset from the rotation axis.
  std::vector<double> before_range_m;
  // The floor boundary row of each column of the `before` image (NaN: none),
  // empty for none. A feature below its column's boundary lies on the floor,
  // nearer than the boundary: its range then comes from its own row (flat
  // floor) instead of before_range_m.
  std::vector<double> before_boundary_row_px;
};

// Estimates the turn between pairs of frames of one robot head. Construction
// validates the options (InputError on a bad value) and precomputes the
// cylindrical resampling used by phase correlation. Estimate() is const and may
// run concurrently.
class RotationEstimator {
 public:
  RotationEstimator(const RobotParams& params, Head head, const RotationOptions& options = {});

  // `before` and `after`: 8-bit grey or BGR images of the parameters' size.
  RotationEstimate Estimate(const cv::Mat& before, const cv::Mat& after,
                            const RotationHints& hints = {}) const;

  const RotationOptions& options() const { return options_; }

 private:
  // Per matched pixel pair: the yaw it implies and how far its elevation moved
  // (pixels; 0 under an exact turn in place).
  struct MatchGeometry {
    std::vector<double> yaw_rad;
    std::vector<double> row_difference_px;
  };

  void BuildCylinderMap();
  RotationEstimate EstimateWithFeatures(const cv::Mat& grey_before, const cv::Mat& grey_after,
                                        const RotationHints& hints) const;
  RotationEstimate EstimateWithPhase(const cv::Mat& grey_before, const cv::Mat& grey_after,
                                     const RotationHints& hints) const;
  cv::Mat PhaseBand(const cv::Mat& grey) const;
  MatchGeometry MatchAngles(const std::vector<cv::Point2d>& before, const std::vector<cv::Point2d>& after,
                            const RotationHints& hints) const;

  RobotParams params_;
  RotationOptions options_;
  CameraModel camera_;
  Eigen::Matrix3d camera_to_robot_;  // rotation part of CameraToRobot(head)
  Eigen::Vector2d camera_xy_m_;      // camera centre on the floor plan, robot frame
  double camera_height_m_ = 0.0;
  cv::Range band_rows_;
  // Phase correlation with the camera model: the band resampled on an
  // azimuth/elevation grid (remap tables) and its angular step.
  cv::Mat cylinder_map_x_, cylinder_map_y_;
  double cylinder_step_rad_ = 0.0;
  cv::Mat phase_window_;  // Hanning window of the phase band's size
};

// One-shot convenience: RotationEstimator(params, head, options).Estimate(...).
RotationEstimate EstimateRotation(const RobotParams& params, Head head, const cv::Mat& before,
                                  const cv::Mat& after, const RotationOptions& options = {},
                                  const RotationHints& hints = {});

}  // namespace rovio
