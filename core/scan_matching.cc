#include "core/scan_matching.h"

#include <Eigen/SVD>
#include <opencv2/core.hpp>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace rovio {
namespace {

double TurnOf(const Eigen::Isometry2d& transform) {
  return std::atan2(transform.linear()(1, 0), transform.linear()(0, 0));
}

}  // namespace

Eigen::Isometry2d FitRigid2D(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to) {
  Eigen::Vector2d mean_from = Eigen::Vector2d::Zero(), mean_to = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    mean_from += from[i];
    mean_to += to[i];
  }
  mean_from /= static_cast<double>(from.size());
  mean_to /= static_cast<double>(to.size());
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < from.size(); ++i) covariance += (from[i] - mean_from) * (to[i] - mean_to).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix2d rotation = svd.matrixV() * svd.matrixU().transpose();
  if (rotation.determinant() < 0.0) {  // a reflection: flip the weaker axis
    Eigen::Matrix2d v = svd.matrixV();
    v.col(1) *= -1.0;
    rotation = v * svd.matrixU().transpose();
  }
  Eigen::Isometry2d transform = Eigen::Isometry2d::Identity();
  transform.linear() = rotation;
  transform.translation() = mean_to - rotation * mean_from;
  return transform;
}

std::vector<Eigen::Vector2d> ThinPoints(const std::vector<Eigen::Vector2d>& points, double cell_m) {
  std::map<std::pair<long, long>, std::pair<Eigen::Vector2d, int>> cells;
  for (const Eigen::Vector2d& p : points) {
    auto& [sum, count] = cells[{std::lround(std::floor(p.x() / cell_m)), std::lround(std::floor(p.y() / cell_m))}];
    if (count == 0) sum.setZero();
    sum += p;
    ++count;
  }
  std::vector<Eigen::Vector2d> thinned;
  thinned.reserve(cells.size());
  for (const auto& [cell, value] : cells) thinned.push_back(value.first / value.second);
  return thinned;
}

IcpResult AlignPoints(const std::vector<Eigen::Vector2d>& source, const std::vector<Eigen::Vector2d>& target,
                      const IcpOptions& options) {
  IcpResult result;
  if (source.size() < 10 || target.size() < 10) return result;
  cv::Mat target_points(static_cast<int>(target.size()), 2, CV_32F);
  for (size_t i = 0; i < target.size(); ++i) {
    target_points.at<float>(static_cast<int>(i), 0) = static_cast<float>(target[i].x());
    target_points.at<float>(static_cast<int>(i), 1) = static_cast<float>(target[i].y());
  }
  // One k-d tree, searched exactly (unlimited checks). FLANN shuffles the
  // points with OpenCV's thread's random generator when it builds the tree, so
  // the same scans matched differently from one call to the next (ties between
  // nearly equidistant points, in float): the tree is built from a fixed
  // state, and the caller's generator is left as it was.
  cv::RNG& rng = cv::theRNG();
  const uint64 caller_state = rng.state;
  rng.state = 0x5eed;
  cv::flann::Index tree(target_points, cv::flann::KDTreeIndexParams(1));
  rng.state = caller_state;
  Eigen::Isometry2d total = Eigen::Isometry2d::Identity();
  cv::Mat query(static_cast<int>(source.size()), 2, CV_32F), indices, distances;
  std::vector<Eigen::Vector2d> from, to;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    // The gate shrinks geometrically from the initial to the final value over the first half.
    const double t = std::min(1.0, iteration / (0.5 * options.max_iterations));
    const double gate = options.initial_gate_m * std::pow(options.final_gate_m / options.initial_gate_m, t);
    for (size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector2d p = total * source[i];
      query.at<float>(static_cast<int>(i), 0) = static_cast<float>(p.x());
      query.at<float>(static_cast<int>(i), 1) = static_cast<float>(p.y());
    }
    tree.knnSearch(query, indices, distances, 1, cv::flann::SearchParams(-1, 0.0f, false));
    from.clear();
    to.clear();
    double squared = 0.0;
    for (size_t i = 0; i < source.size(); ++i) {
      const float d2 = distances.at<float>(static_cast<int>(i), 0);  // squared L2
      if (d2 > gate * gate) continue;
      from.push_back(total * source[i]);
      to.push_back(target[indices.at<int>(static_cast<int>(i), 0)]);
      squared += d2;
    }
    result.iterations = iteration + 1;
    result.inlier_fraction = static_cast<double>(from.size()) / source.size();
    result.rms_m = from.empty() ? 0.0 : std::sqrt(squared / from.size());
    if (from.size() < 10) return result;
    const Eigen::Isometry2d step = FitRigid2D(from, to);
    total = step * total;
    const double moved = step.translation().norm() + std::abs(TurnOf(step));
    if (t >= 1.0 && moved < options.converged_m) break;
  }
  result.transform = total;
  const double turn = std::abs(TurnOf(total));
  result.ok = result.inlier_fraction >= options.min_inlier_fraction &&
              total.translation().norm() <= options.max_correction_m && turn <= options.max_correction_rad;
  return result;
}

namespace {

// Distance (metres) from any point of a raster to the nearest target point.
class DistanceMap {
 public:
  DistanceMap(const std::vector<Eigen::Vector2d>& target, double cell_m, double margin_m) : cell_m_(cell_m) {
    Eigen::Vector2d lo = target.front(), hi = target.front();
    for (const Eigen::Vector2d& p : target) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    origin_ = lo - Eigen::Vector2d::Constant(margin_m);
    const Eigen::Vector2d size = (hi - lo + Eigen::Vector2d::Constant(2.0 * margin_m)) / cell_m;
    cv::Mat free(static_cast<int>(std::ceil(size.y())) + 1, static_cast<int>(std::ceil(size.x())) + 1, CV_8UC1,
                 cv::Scalar(255));
    for (const Eigen::Vector2d& p : target) free.at<uchar>(Cell(p)) = 0;
    cv::distanceTransform(free, distance_px_, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  }

  // Metres to the nearest target point; +inf outside the raster.
  double DistanceM(const Eigen::Vector2d& p) const {
    const cv::Point cell = Cell(p);
    if (cell.x < 0 || cell.y < 0 || cell.x >= distance_px_.cols || cell.y >= distance_px_.rows) {
      return std::numeric_limits<double>::infinity();
    }
    return distance_px_.at<float>(cell) * cell_m_;
  }

 private:
  cv::Point Cell(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d c = (p - origin_) / cell_m_;
    return {static_cast<int>(std::floor(c.x())), static_cast<int>(std::floor(c.y()))};
  }

  double cell_m_;
  Eigen::Vector2d origin_;
  cv::Mat distance_px_;  // CV_32F
};

struct Guess {
  Eigen::Isometry2d transform;
  double score = 0.0;
};

}  // namespace

IcpResult AlignPointsWithSearch(const std::vector<Eigen::Vector2d>& source,
                                const std::vector<Eigen::Vector2d>& target, const Eigen::Vector2d& pivot,
                                const IcpSearchOptions& search, const IcpOptions& options) {
  if (source.size() < 10 || target.size() < 10) return {};
  const DistanceMap distance(target, search.raster_m, search.max_shift_m + search.score_gate_m + 0.1);
  std::vector<Guess> guesses;
  const int yaw_steps = static_cast<int>(std::floor(search.max_yaw_rad / search.yaw_step_rad + 1e-9));
  const int shift_steps = static_cast<int>(std::floor(search.max_shift_m / search.shift_step_m + 1e-9));
  for (int k = -yaw_steps; k <= yaw_steps; ++k) {
    const Eigen::Rotation2Dd turn(k * search.yaw_step_rad);
    // Turned about the pivot: x -> R (x - pivot) + pivot.
    Eigen::Isometry2d turned = Eigen::Isometry2d::Identity();
    turned.linear() = turn.toRotationMatrix();
    turned.translation() = pivot - turn * pivot;
    for (int i = -shift_steps; i <= shift_steps; ++i) {
      for (int j = -shift_steps; j <= shift_steps; ++j) {
        Eigen::Isometry2d guess = turned;
        guess.translation() += Eigen::Vector2d(i * search.shift_step_m, j * search.shift_step_m);
        int near = 0;
        for (const Eigen::Vector2d& p : source) near += distance.DistanceM(guess * p) <= search.score_gate_m;
        guesses.push_back({guess, static_cast<double>(near) / source.size()});
      }
    }
  }
  const size_t refined = std::min<size_t>(std::max(1, search.refined), guesses.size());
  std::partial_sort(guesses.begin(), guesses.begin() + refined, guesses.end(),
                    [](const Guess& a, const Guess& b) { return a.score > b.score; });

  // ICP from each of the best guesses, without its own limits (checked on the total below).
  IcpOptions unlimited = options;
  unlimited.max_correction_m = std::numeric_limits<double>::infinity();
  unlimited.max_correction_rad = std::numeric_limits<double>::infinity();
  IcpResult best;
  std::vector<Eigen::Vector2d> placed(source.size());
  for (size_t g = 0; g < refined; ++g) {
    std::transform(source.begin(), source.end(), placed.begin(),
                   [&](const Eigen::Vector2d& p) { return guesses[g].transform * p; });
    IcpResult result = AlignPoints(placed, target, unlimited);
    result.transform = result.transform * guesses[g].transform;
    const bool better = result.inlier_fraction > best.inlier_fraction + 1e-9 ||
                        (std::abs(result.inlier_fraction - best.inlier_fraction) <= 1e-9 && result.rms_m < best.rms_m);
    if (g == 0 || better) best = result;
  }
  // The pivot's move and the turn, against the search range plus ICP's own limits.
  const double moved_m = (best.transform * pivot - pivot).norm();
  best.ok = best.inlier_fraction >= options.min_inlier_fraction &&
            moved_m <= std::sqrt(2.0) * search.max_shift_m + options.max_correction_m &&
            std::abs(TurnOf(best.transform)) <= search.max_yaw_rad + options.max_correction_rad;
  return best;
}

}  // namespace rovio
