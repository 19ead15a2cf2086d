#include "core/magnification_ranging.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "core/error.h"

namespace rovio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  std::vector<Eigen::Vector2d> motion_plane;  // q of each keypoint (NaN: ray not forward)
};

cv::Ptr<cv::Feature2D> MakeDetector(const MagnificationOptions& o) {
  switch (o.features) {
    case MagnificationFeatures::kSift:
      return cv::SIFT::create(o.max_features, 3, o.sift_contrast_threshold);
    case MagnificationFeatures::kOrb:
      return cv::ORB::create(o.max_features, 1.2f, 8, 15, 0, 2, cv::ORB::HARRIS_SCORE, 31, o.orb_fast_threshold);
    case MagnificationFeatures::kAkaze:
      return cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, static_cast<float>(o.akaze_threshold));
  }
  return cv::SIFT::create(o.max_features, 3, o.sift_contrast_threshold);
}

cv::Mat GreyOf(const cv::Mat& image, const RobotParams& params, const char* which) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw InputError("", which, "expected an 8-bit grey or BGR image");
  }
  if (image.cols != params.width || image.rows != params.height) {
    throw InputError("", which,
                     "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         ", the parameter file's camera " + std::to_string(params.width) + "x" +
                         std::to_string(params.height));
  }
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

Features DetectFeatures(const cv::Mat& grey, const HeadRays& rays, const MagnificationOptions& options) {
  Features f;
  MakeDetector(options)->detectAndCompute(grey, cv::noArray(), f.keypoints, f.descriptors);
  std::vector<cv::Point2d> pixels;
  pixels.reserve(f.keypoints.size());
  for (const cv::KeyPoint& k : f.keypoints) pixels.emplace_back(k.pt.x, k.pt.y);
  for (const Eigen::Vector3d& ray : rays.RaysRobot(pixels)) f.motion_plane.push_back(MotionPlanePoint(ray));
  return f;
}

double DescriptorDistance(const cv::Mat& a, int i, const cv::Mat& b, int j) {
  const int norm = a.type() == CV_8U ? cv::NORM_HAMMING : cv::NORM_L2;
  return cv::norm(a.row(i), b.row(j), norm);
}

// Second-image features on the radial line of a first-image feature, expanded
// as a distance in [min_range_m, max_range_m] allows.
bool MotionAllows(const Eigen::Vector2d& q1, const Eigen::Vector2d& q2, double size_ratio, double move_m,
                  double focal_px, const MagnificationOptions& o) {
  const double r1 = q1.norm();
  const Eigen::Vector2d radial = q1 / r1;
  const double along = q2.dot(radial);
  const double across = std::abs(radial.x() * q2.y() - radial.y() * q2.x());
  if (across * focal_px > o.radial_tolerance_px) return false;
  const double s = along / r1;
  if (!(s >= 1.0 + move_m / o.max_range_m && s <= 1.0 + move_m / o.min_range_m)) return false;
  return std::abs(std::log(size_ratio / s)) <= std::log(o.scale_tolerance);
}

struct Match {
  int first = 0;
  int second = 0;
  double distance = 0.0;
};

// Guided matching: each first-image feature against the motion's candidates
// only, Lowe's ratio test among them, kept when mutual.
std::vector<Match> MatchAlongRadialLines(const Features& a, const Features& b, double move_m, double focal_px,
                                         const MagnificationOptions& o) {
  const double min_r = o.min_foe_distance_px / focal_px;
  std::vector<Match> matches;
  for (int i = 0; i < static_cast<int>(a.keypoints.size()); ++i) {
    const Eigen::Vector2d& q1 = a.motion_plane[i];
    if (!q1.allFinite() || q1.norm() < min_r) continue;
    double best = std::numeric_limits<double>::infinity(), second_best = best;
    int best_j = -1;
    for (int j = 0; j < static_cast<int>(b.keypoints.size()); ++j) {
      const Eigen::Vector2d& q2 = b.motion_plane[j];
      const double size_ratio = b.keypoints[j].size / a.keypoints[i].size;
      if (!q2.allFinite() || !MotionAllows(q1, q2, size_ratio, move_m, focal_px, o)) continue;
      const double d = DescriptorDistance(a.descriptors, i, b.descriptors, j);
      if (d < best) {
        second_best = best;
        best = d;
        best_j = j;
      } else if (d < second_best) {
        second_best = d;
      }
    }
    if (best_j >= 0 && best < o.ratio_test * second_best) matches.push_back({i, best_j, best});
  }
  // Mutual: the second feature's best candidate among the first image's
  // features its motion allows is this one (a wrong match on a repeated
  // texture seldom is).
  std::vector<Match> mutual;
  for (const Match& m : matches) {
    const Eigen::Vector2d& q2 = b.motion_plane[m.second];
    bool best = true;
    for (int i = 0; i < static_cast<int>(a.keypoints.size()) && best; ++i) {
      if (i == m.first) continue;
      const Eigen::Vector2d& q1 = a.motion_plane[i];
      if (!q1.allFinite() || q1.norm() < min_r) continue;
      const double size_ratio = b.keypoints[m.second].size / a.keypoints[i].size;
      if (!MotionAllows(q1, q2, size_ratio, move_m, focal_px, o)) continue;
      best = DescriptorDistance(a.descriptors, i, b.descriptors, m.second) > m.distance;
    }
    if (best) mutual.push_back(m);
  }
  return mutual;
}

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

// Drops points whose distance is far from their image neighbours' median.
std::vector<MagnifiedPoint> KeepAgreeingWithNeighbours(const std::vector<MagnifiedPoint>& points,
                                                       const MagnificationOptions& o, int* rejected) {
  if (o.neighbour_radius_px <= 0.0) return points;
  std::vector<MagnifiedPoint> kept;
  const double r2 = o.neighbour_radius_px * o.neighbour_radius_px;
  for (size_t i = 0; i < points.size(); ++i) {
    std::vector<double> near;
    for (size_t j = 0; j < points.size(); ++j) {
      if (i != j && (points[j].pixel_second - points[i].pixel_second).squaredNorm() <= r2) {
        near.push_back(points[j].depth_second_m);
      }
    }
    if (static_cast<int>(near.size()) >= o.min_neighbours) {
      const double median = Median(near);
      if (std::abs(points[i].depth_second_m - median) > o.neighbour_tolerance * median) {
        ++*rejected;
        continue;
      }
    }
    kept.push_back(points[i]);
  }
  return kept;
}

}  // namespace

const char* MagnificationFeaturesName(MagnificationFeatures features) {
  switch (features) {
    case MagnificationFeatures::kSift: return "sift";
    case MagnificationFeatures::kOrb: return "orb";
    case MagnificationFeatures::kAkaze: return "akaze";
  }
  return "sift";
}

MagnificationFeatures ParseMagnificationFeatures(const std::string& name, const std::string& file,
                                                 const std::string& field) {
  for (MagnificationFeatures f : {MagnificationFeatures::kSift, MagnificationFeatures::kOrb, MagnificationFeatures::kAkaze}) {
    if (name == MagnificationFeaturesName(f)) return f;
  }
  throw InputError(file, field, "unknown feature type \"" + name + "\" (expected sift|orb|akaze)");
}

Eigen::Vector2d MotionPlanePoint(const Eigen::Vector3d& ray_robot) {
  if (!(ray_robot.x() > 0.0)) return Eigen::Vector2d::Constant(kNaN);
  return Eigen::Vector2d(ray_robot.y() / ray_robot.x(), ray_robot.z() / ray_robot.x());
}

double DepthFromSecondM(double r_first, double r_second, double move_m) {
  if (!(r_first > 0.0 && r_second > r_first)) return kNaN;
  return move_m * r_first / (r_second - r_first);
}

double DepthFromFirstM(double r_first, double r_second, double move_m) {
  if (!(r_first > 0.0 && r_second > r_first)) return kNaN;
  return move_m * r_second / (r_second - r_first);
}

std::vector<MagnifiedPoint> RangeMatchedPixels(const HeadRays& rays, const std::vector<cv::Point2d>& first,
                                               const std::vector<cv::Point2d>& second, double move_m,
                                               double keypoint_sigma_px) {
  if (first.size() != second.size()) throw std::invalid_argument("RangeMatchedPixels: pixel lists differ in length");
  const std::vector<Eigen::Vector3d> rays1 = rays.RaysRobot(first);
  const std::vector<Eigen::Vector3d> rays2 = rays.RaysRobot(second);
  const Eigen::Vector3d c2 = rays.centre_robot() + Eigen::Vector3d(move_m, 0.0, 0.0);
  const double sigma_q = keypoint_sigma_px / rays.camera().intrinsics().fx;
  std::vector<MagnifiedPoint> points(first.size());
  for (size_t i = 0; i < first.size(); ++i) {
    MagnifiedPoint& p = points[i];
    p.pixel_first = {first[i].x, first[i].y};
    p.pixel_second = {second[i].x, second[i].y};
    const Eigen::Vector2d q1 = MotionPlanePoint(rays1[i]);
    const Eigen::Vector2d q2 = MotionPlanePoint(rays2[i]);
    if (!q1.allFinite() || !q2.allFinite() || q1.norm() <= 0.0) continue;
    // The radial component of q2 along q1's direction measures the expansion;
    // what lies across it is the residual of the pure-translation model.
    const double r1 = q1.norm();
    const Eigen::Vector2d radial = q1 / r1;
    const double r2 = q2.dot(radial);
    p.radial_residual_px =
        std::abs(radial.x() * q2.y() - radial.y() * q2.x()) * rays.camera().intrinsics().fx;
    p.expansion = r2 / r1;
    p.depth_second_m = DepthFromSecondM(r1, r2, move_m);
    p.depth_first_m = DepthFromFirstM(r1, r2, move_m);
    if (!std::isfinite(p.depth_second_m)) continue;
    // s = r2 / r1: ds = dr2 / r1 - s dr1 / r1; D2 = move / (s - 1): dD2 = -D2^2 / move ds.
    const double sigma_s = sigma_q / r1 * std::sqrt(1.0 + p.expansion * p.expansion);
    p.sigma_m = p.depth_second_m * p.depth_second_m / move_m * sigma_s;
    const Eigen::Vector3d& ray = rays2[i];
    p.point_robot = c2 + ray * (p.depth_second_m / ray.x());
    const Eigen::Vector2d horizontal = (p.point_robot - c2).head<2>();
    p.range_second_m = horizontal.norm();
    p.bearing_rad = std::atan2(horizontal.y(), horizontal.x());
  }
  return points;
}

MagnificationResult RangeByMagnification(const cv::Mat& first, const cv::Mat& second, const RobotParams& params,
                                         Head head, double move_m, const MagnificationOptions& options) {
  if (!(move_m > 0.0) || !std::isfinite(move_m)) {
    throw InputError("", "forward_m", "the move between the images must be a positive forward distance");
  }
  const HeadRays rays(params, head);
  const double focal_px = params.camera.fx;
  const Features a = DetectFeatures(GreyOf(first, params, "first image"), rays, options);
  const Features b = DetectFeatures(GreyOf(second, params, "second image"), rays, options);
  MagnificationResult result;
  result.keypoints_first = static_cast<int>(a.keypoints.size());
  result.keypoints_second = static_cast<int>(b.keypoints.size());
  const std::vector<Match> matches = MatchAlongRadialLines(a, b, move_m, focal_px, options);
  result.matches = static_cast<int>(matches.size());
  std::vector<cv::Point2d> pixels1, pixels2;
  for (const Match& m : matches) {
    pixels1.emplace_back(a.keypoints[m.first].pt.x, a.keypoints[m.first].pt.y);
    pixels2.emplace_back(b.keypoints[m.second].pt.x, b.keypoints[m.second].pt.y);
  }
  std::vector<MagnifiedPoint> ranged;
  for (const MagnifiedPoint& p : RangeMatchedPixels(rays, pixels1, pixels2, move_m, options.keypoint_sigma_px)) {
    const bool usable = std::isfinite(p.depth_second_m) && p.depth_second_m >= options.min_range_m &&
                        p.depth_second_m <= options.max_range_m &&
                        p.sigma_m <= options.max_relative_sigma * p.depth_second_m;
    if (!usable) {
      ++result.rejected_sigma;
      continue;
    }
    ranged.push_back(p);
  }
  result.points = KeepAgreeingWithNeighbours(ranged, options, &result.rejected_neighbours);
  return result;
}

namespace {

cv::Mat ReadPairImage(const Dataset& dataset, const Frame& frame, const RobotParams& params,
                      const std::string& params_file) {
  const std::string path = dataset.PathOf(frame.image);
  cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) throw InputError(path, "", "cannot read the image (frame " + frame.id + ")");
  if (image.cols != params.width || image.rows != params.height) {
    throw InputError(params_file, "image",
                     "the parameter file is for " + std::to_string(params.width) + "x" +
                         std::to_string(params.height) + " images but frame " + frame.id + " (" + path + ") is " +
                         std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
  return image;
}

}  // namespace

std::vector<PairMagnification> RangeForwardPairs(const Dataset& dataset, const RobotParams& params,
                                                 const std::string& params_file, const MagnificationOptions& options,
                                                 int threads) {
  const std::vector<ForwardPair> pairs = ForwardPairs(dataset);
  std::vector<PairMagnification> out(pairs.size());
  std::atomic<size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  const auto work = [&]() {
    for (size_t i = next++; i < pairs.size(); i = next++) {
      try {
        PairMagnification& p = out[i];
        p.pair = pairs[i];
        p.head = *pairs[i].first->head;
        p.result = RangeByMagnification(ReadPairImage(dataset, *pairs[i].first, params, params_file),
                                        ReadPairImage(dataset, *pairs[i].second, params, params_file), params,
                                        p.head, pairs[i].move_m, options);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = pairs.size();
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()),
                                          static_cast<int>(pairs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return out;
}

double MagnifiedObstacleMinHeightM(const MagnifiedObstacleOptions& options, const RobotParams& params) {
  if (std::isfinite(options.min_height_m)) return options.min_height_m;
  return std::max(params.down.height_m, params.up.height_m) + 0.01;
}

MagnifiedObstacles AddMagnifiedObstacles(const std::vector<PairMagnification>& pairs, const RobotParams& params,
                                         const std::function<std::optional<Pose2D>(int station, int step)>& first_pose,
                                         const MagnifiedObstacleOptions& options, OccupancyGrid& grid) {
  MagnifiedObstacles out;
  const double min_height_m = MagnifiedObstacleMinHeightM(options, params);
  // Every point in range and height, with the second camera it was seen from.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector2d>> candidates;
  for (const PairMagnification& p : pairs) {
    const std::optional<Pose2D> pose = first_pose(*p.pair.first->station, *p.pair.first->step);
    if (!pose) continue;
    ++out.pairs;
    const Eigen::Isometry3d to_world = RobotToWorld(*pose);
    const Eigen::Vector3d camera = to_world * (CameraToRobot(params.head(p.head)).translation() +
                                               Eigen::Vector3d(p.pair.move_m, 0.0, 0.0));
    for (const MagnifiedPoint& m : p.result.points) {
      if (!(m.point_robot.z() >= min_height_m && m.point_robot.z() <= options.max_height_m)) continue;
      if (!(m.range_second_m <= options.max_range_m)) continue;
      candidates.emplace_back(to_world * m.point_robot, camera.head<2>());
    }
  }
  // Supported points only; each marks its cell with a hit ray that clears nothing.
  const double r2 = options.support_radius_m * options.support_radius_m;
  std::set<std::pair<int, int>> marked;
  const double cell = grid.geometry().cell_m;
  for (size_t i = 0; i < candidates.size(); ++i) {
    int support = 0;
    for (size_t j = 0; j < candidates.size() && support < options.min_support; ++j) {
      if (j != i && (candidates[j].first - candidates[i].first).squaredNorm() <= r2) ++support;
    }
    if (support < options.min_support) continue;
    const Eigen::Vector3d& world = candidates[i].first;
    out.points_world.push_back(world);
    // A ray of no length from the point to itself: its cell is hit, nothing is
    // cleared, and the grid's max_range_m (which would turn a far hit into a
    // free ray) does not apply: the range was checked above.
    const RayEnd hit{world.head<2>(), true, std::numeric_limits<double>::infinity()};
    grid.InsertScan(hit.end_xy, {hit});
    // Enough hits to outweigh the free rays (clamped log-odds: a few dozen at most).
    for (int k = 0; options.occupy && k < 64 && grid.StateAt(hit.end_xy) != CellState::kOccupied; ++k) {
      grid.InsertScan(hit.end_xy, {hit});
    }
    marked.insert({static_cast<int>(std::floor(world.x() / cell)), static_cast<int>(std::floor(world.y() / cell))});
  }
  out.cells = static_cast<int>(marked.size());
  return out;
}

}  // namespace rovio
