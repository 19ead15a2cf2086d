#pragma once

// Ranging by feature magnification (the second paper's future work): a
// feature grows in the image as the robot drives straight at it. Two images of
// one head, taken `move_m` apart by a straight forward drive, are matched, and
// each match's expansion away from the focus of expansion (FOE) gives its
// distance. Works for anything with texture, off the floor too (a desk top),
// where the floor-contact ranging of core/ranging.h sees nothing.
//
// Geometry (docs/magnification.md). The rays of both images are undistorted
// and turned into the robot frame (x forward, y left, z up), and each is put on
// the plane one metre ahead along the motion, x = 1:  q = (y / x, z / x). In
// these coordinates the FOE is q = 0 whatever the head's pitch, yaw or roll,
// and a point at forward distance D (along the motion, from the camera
// centre) and lateral offset (Y, Z) is seen at q = (Y, Z) / D. After the move
// D2 = D1 - move, so
//   q2 = q1 * D1 / D2,   s = |q2| / |q1| = D1 / D2 = 1 + move / D2,
//   D2 = move / (s - 1) = move * |q1| / (|q2| - |q1|)     (from the SECOND position),
//   D1 = move * s / (s - 1) = move * |q2| / (|q2| - |q1|)  (from the first).
// Issue 13 writes d = move * s2 / (s2 - s1) "from the second camera position";
// with s proportional to 1 / depth that expression is D1, the distance from
// the FIRST position; from the second it is move * s1 / (s2 - s1). Sizes are
// proportional to 1 / depth along the direction the image plane is normal
// to, here the motion direction (a pitched camera's own optical-axis depth
// would need the move's component along that axis, move * cos(pitch), and
// sizes measured about the FOE, not the image centre). A match that does not
// lie on its radial line through the FOE (q2 not parallel to q1) is not
// consistent with pure forward translation and is rejected.
//
// Per point about the FOE, not the spread of a group of matches about their
// centroid: a group's spread grows by D1 / D2 only when all of it lies at one
// depth (a box corner, a desk top's 0.6 m underside or a group straddling an
// edge do not), and it would need the matches segmented into objects first;
// about the FOE every match is exact on its own and carries the radial test.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/bearing.h"
#include "core/camera_model.h"
#include "core/dataset.h"
#include "core/occupancy_grid.h"
#include "core/robot_params.h"

namespace rovio {

enum class MagnificationFeatures { kSift, kOrb, kAkaze };
const char* MagnificationFeaturesName(MagnificationFeatures features);  // "sift", "orb", "akaze"
// Throws InputError(file, field, ...) for an unknown name.
MagnificationFeatures ParseMagnificationFeatures(const std::string& name, const std::string& file,
                                                 const std::string& field);

struct MagnificationOptions {
  MagnificationFeatures features = MagnificationFeatures::kSift;  // measured best, docs/magnification.md
  int max_features = 4000;    // per image
  // Detector sensitivity: the synthetic textures (cardboard fibres, wood grain)
  // are faint, and OpenCV's defaults (0.04, 20, 0.001) find a few dozen
  // features in a whole view.
  double sift_contrast_threshold = 0.01;
  int orb_fast_threshold = 5;
  double akaze_threshold = 0.0001;
  double ratio_test = 0.8;    // among the candidates the motion allows (guided matching)
  // A match must lie within this many pixels of its radial line through the FOE.
  double radial_tolerance_px = 1.5;
  // ... and its keypoints' sizes must have grown as its position did: the
  // ratio size2 / size1 within this factor of the expansion s (either way).
  // The carpet's repetitive texture otherwise gives wrong matches along the
  // radial line, at s near 2 (obstacles 0.2 m ahead that are not there).
  double scale_tolerance = 1.15;
  // The distances (from the second position, along the motion) a match may
  // have; they bound the expansion s = 1 + move / D2 the matcher accepts.
  double min_range_m = 0.15;
  double max_range_m = 5.0;
  // Features closer than this to the FOE (first image, pixels on the x = 1
  // plane times fx) carry no expansion worth measuring.
  double min_foe_distance_px = 12.0;
  // Position error of a keypoint (pixels): the per-point sigma's input.
  double keypoint_sigma_px = 0.5;
  // A point is kept when its predicted standard deviation is at most this
  // fraction of its distance.
  double max_relative_sigma = 0.15;
  // Local agreement: a point whose distance differs from the median of its
  // neighbours (within neighbour_radius_px in the second image, at least
  // min_neighbours of them) by more than neighbour_tolerance of that median
  // is an outlier (a wrong match that happened to lie on the radial line).
  // neighbour_radius_px 0: no check.
  double neighbour_radius_px = 24.0;
  int min_neighbours = 3;
  double neighbour_tolerance = 0.3;
};

// One ranged feature.
struct MagnifiedPoint {
  Eigen::Vector2d pixel_first = Eigen::Vector2d::Zero();   // distorted pixel, first image
  Eigen::Vector2d pixel_second = Eigen::Vector2d::Zero();  // ... second image
  double expansion = std::numeric_limits<double>::quiet_NaN();  // s = |q2| / |q1|
  double depth_first_m = std::numeric_limits<double>::quiet_NaN();   // D1, along the motion
  double depth_second_m = std::numeric_limits<double>::quiet_NaN();  // D2
  double sigma_m = std::numeric_limits<double>::quiet_NaN();         // predicted sd of D2
  double radial_residual_px = 0.0;  // distance of the second pixel from its radial line
  // The feature in the robot frame of the FIRST image (x forward, y left, z up;
  // metres): second camera centre + its ray scaled to forward distance D2.
  Eigen::Vector3d point_robot = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // Horizontal distance from the second camera centre, and the bearing
  // (counter-clockwise from straight ahead) of the feature from it.
  double range_second_m = std::numeric_limits<double>::quiet_NaN();
  double bearing_rad = std::numeric_limits<double>::quiet_NaN();
};

struct MagnificationResult {
  std::vector<MagnifiedPoint> points;
  int keypoints_first = 0;
  int keypoints_second = 0;
  int matches = 0;             // passed the ratio test among the motion's candidates
  int rejected_sigma = 0;      // too close to the FOE or too far for this move
  int rejected_neighbours = 0;  // disagreed with their neighbours
};

// ---------------------------------------------------------------------------
// Geometry (exact; no images).

// A robot-frame ray on the motion plane x = 1: (y / x, z / x); NaN when the ray
// does not point forward (x <= 0).
Eigen::Vector2d MotionPlanePoint(const Eigen::Vector3d& ray_robot);
// D2 = move * r1 / (r2 - r1): forward distance from the second position of a
// feature at radial distance r1 (first image) and r2 (second) from the FOE.
// NaN unless r2 > r1 > 0.
double DepthFromSecondM(double r_first, double r_second, double move_m);
// D1 = move * r2 / (r2 - r1) (the formula): from the first position.
double DepthFromFirstM(double r_first, double r_second, double move_m);

// Ranges matched pixel pairs (distorted pixels of `head`'s images, the second
// taken after a straight forward move of `move_m`): expansion, distances,
// predicted sigma, robot-frame point. No rejection here besides non-finite
// geometry (a point whose rays do not point forward, or does not expand, gets
// NaN distances); RangeByMagnification filters.
std::vector<MagnifiedPoint> RangeMatchedPixels(const HeadRays& rays, const std::vector<cv::Point2d>& first,
                                               const std::vector<cv::Point2d>& second, double move_m,
                                               double keypoint_sigma_px = 0.5);

// ---------------------------------------------------------------------------
// Images.

// Detects features in both images (8-bit, grey or BGR, the robot's image size;
// InputError otherwise), matches them guided by the motion (each first-image
// feature only against second-image features on its radial line, expanded
// within [min_range_m, max_range_m], their keypoint sizes grown alike; ratio
// test, mutual), ranges the matches and keeps those whose predicted sigma and
// neighbours agree. `move_m` > 0.
MagnificationResult RangeByMagnification(const cv::Mat& first, const cv::Mat& second, const RobotParams& params,
                                         Head head, double move_m, const MagnificationOptions& options = {});

// ---------------------------------------------------------------------------
// A dataset's forward pairs (core/dataset.h ForwardPairs).

struct PairMagnification {
  ForwardPair pair;
  Head head = Head::kDown;
  MagnificationResult result;
};

// Every forward pair of `dataset` ranged with `params`. Throws InputError
// naming the image for one that cannot be read or is not the parameter
// file's size. `threads` <= 0: one per core.
std::vector<PairMagnification> RangeForwardPairs(const Dataset& dataset, const RobotParams& params,
                                                 const std::string& params_file,
                                                 const MagnificationOptions& options = {}, int threads = 0);

// How ranged points become map obstacles.
struct MagnifiedObstacleOptions {
  // Only features ranged higher than this above the floor become obstacles
  // (NaN: 1 cm above the higher camera). A feature seen along a ray that
  // points down lies between the floor and the camera whatever its range, so
  // a wrong match on the floor's texture (the carpet repeats; such matches
  // range it at about half its distance, lifted off the floor) can never be
  // ranged above the camera. Lower obstacles are the floor ranging's
  // (core/ranging.h); magnification is for what is off the floor.
  double min_height_m = std::numeric_limits<double>::quiet_NaN();
  double max_height_m = 2.5;
  double max_range_m = 2.5;  // horizontal, from the second camera
  // A point is mapped only with at least min_support other points (of any
  // pair) within support_radius_m of it in 3D: one wrong match does not draw
  // an obstacle, while a desk's edge, seen as a sparse row of features, does.
  int min_support = 1;
  double support_radius_m = 0.10;
  // A supported point's cell is made occupied even where other rays saw the
  // floor free: the floor under a desk top is free to the floor ranging (its
  // rays pass under the top), and the top is what magnification is for.
  // false: each point is one ordinary hit (log-odds decide).
  bool occupy = true;
};

struct MagnifiedObstacles {
  std::vector<Eigen::Vector3d> points_world;  // every point mapped (height, range, support), world frame
  int cells = 0;                               // cells they marked
  int pairs = 0;                               // pairs whose first image had a pose
};

// options.min_height_m, or its default for `params` (1 cm above the higher camera).
double MagnifiedObstacleMinHeightM(const MagnifiedObstacleOptions& options, const RobotParams& params);

// The points of each pair put in the world through `first_pose(station, step)`
// (the robot pose of the pair's scan frame; nullopt: the pair is skipped),
// and their cells marked occupied in `grid` without clearing any free space
// (a hit ray with no free part: magnification says where something is, never
// that the floor before it is empty).
MagnifiedObstacles AddMagnifiedObstacles(const std::vector<PairMagnification>& pairs, const RobotParams& params,
                                         const std::function<std::optional<Pose2D>(int station, int step)>& first_pose,
                                         const MagnifiedObstacleOptions& options, OccupancyGrid& grid);

}  // namespace rovio
