#include "eval/magnification_error.h"

#include <cmath>
#include <limits>

#include "core/bearing.h"
#include "core/camera_model.h"
#include "core/error.h"

namespace rovio {
namespace {

constexpr double kEps = 1e-9;

bool InsidePolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

// The first crossing of the ray with the prism's sides and caps (t > kEps).
double PrismHit(const TruthPrism& prism, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector2d o2 = o.head<2>(), d2 = d.head<2>();
  const size_t n = prism.footprint.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = prism.footprint[i], e = prism.footprint[(i + 1) % n] - a;
    // o2 + t d2 = a + u e
    const double den = d2.x() * (-e.y()) - d2.y() * (-e.x());
    if (std::abs(den) < 1e-15) continue;
    const Eigen::Vector2d r = a - o2;
    const double t = (r.x() * (-e.y()) - r.y() * (-e.x())) / den;
    const double u = (d2.x() * r.y() - d2.y() * r.x()) / den;
    if (t <= kEps || u < 0.0 || u > 1.0) continue;
    const double z = o.z() + t * d.z();
    if (z >= prism.z0_m && z <= prism.z1_m) best = std::min(best, t);
  }
  if (std::abs(d.z()) > 1e-15) {
    for (double z : {prism.z0_m, prism.z1_m}) {
      const double t = (z - o.z()) / d.z();
      if (t > kEps && InsidePolygon(prism.footprint, o2 + t * d2)) best = std::min(best, t);
    }
  }
  return best;
}

double Number(const Json& value, const std::string& file, const std::string& field) {
  if (!value.is_number() || !std::isfinite(value.get<double>())) throw InputError(file, field, "expected a finite number");
  return value.get<double>();
}

}  // namespace

std::vector<TruthPrism> TruthPrismsFromSceneTruth(const Json& scene_truth, const std::string& file) {
  std::vector<TruthPrism> prisms;
  if (!scene_truth.is_object() || !scene_truth.contains("obstacles")) return prisms;
  const Json& obstacles = scene_truth["obstacles"];
  if (!obstacles.is_array()) throw InputError(file, "scene_truth.obstacles", "expected an array");
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const std::string path = "scene_truth.obstacles[" + std::to_string(i) + "]";
    const Json& o = obstacles[i];
    if (!o.is_object() || !o.contains("footprint") || !o["footprint"].is_array() || o["footprint"].size() < 3) {
      throw InputError(file, path + ".footprint", "expected an array of at least 3 [x, y] points");
    }
    TruthPrism prism;
    for (size_t k = 0; k < o["footprint"].size(); ++k) {
      const Json& p = o["footprint"][k];
      const std::string field = path + ".footprint[" + std::to_string(k) + "]";
      if (!p.is_array() || p.size() != 2) throw InputError(file, field, "expected [x, y]");
      prism.footprint.emplace_back(Number(p[0], file, field), Number(p[1], file, field));
    }
    prism.z1_m = 2.5;
    if (o.contains("z_range_m")) {
      const Json& z = o["z_range_m"];
      if (!z.is_array() || z.size() != 2) throw InputError(file, path + ".z_range_m", "expected [z0, z1]");
      prism.z0_m = Number(z[0], file, path + ".z_range_m");
      prism.z1_m = Number(z[1], file, path + ".z_range_m");
      if (!(prism.z1_m > prism.z0_m)) throw InputError(file, path + ".z_range_m", "z1 must be above z0");
    }
    if (o.contains("label") && o["label"].is_string()) prism.label = o["label"].get<std::string>();
    prisms.push_back(std::move(prism));
  }
  return prisms;
}

double FirstSurfaceDistanceM(const std::vector<TruthPrism>& prisms, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& dir, std::string* label) {
  double best = std::numeric_limits<double>::infinity();
  std::string what;
  if (dir.z() < -1e-15) {
    best = -origin.z() / dir.z();
    what = "floor";
  }
  for (const TruthPrism& prism : prisms) {
    const double t = PrismHit(prism, origin, dir);
    if (t < best) best = t, what = prism.label;
  }
  if (label) *label = what;
  return std::isfinite(best) ? best : std::numeric_limits<double>::quiet_NaN();
}

MagnificationTruthResult MagnificationAgainstTruth(const Dataset& dataset, const RobotParams& params,
                                                   const std::string& params_file,
                                                   const std::optional<RobotParams>& truth_params,
                                                   const MagnificationOptions& method, double min_height_m,
                                                   int threads) {
  MagnificationTruthResult out;
  const std::vector<ForwardPair> pairs = ForwardPairs(dataset);
  if (pairs.empty()) {
    out.not_measurable = "the dataset has no forward frames (rovio synth --sets scan,forward)";
    return out;
  }
  const std::string manifest = dataset.PathOf("manifest.json");
  const std::vector<TruthPrism> prisms = TruthPrismsFromSceneTruth(dataset.scene_truth, manifest);
  if (prisms.empty()) {
    out.not_measurable = "the dataset's scene_truth has no obstacles to measure the forward pairs against";
    return out;
  }
  for (const ForwardPair& p : pairs) {
    if (!p.second->pose_truth) {
      out.not_measurable = "forward frame " + p.second->id + " has no pose_truth";
      return out;
    }
  }
  const RobotParams& truth = truth_params ? *truth_params : params;
  MagnifiedObstacleOptions height;
  height.min_height_m = min_height_m;
  min_height_m = MagnifiedObstacleMinHeightM(height, params);
  const std::vector<PairMagnification> ranged = RangeForwardPairs(dataset, params, params_file, method, threads);
  for (const PairMagnification& pair : ranged) {
    ++out.pairs;
    const FramePose& fp = *pair.pair.second->pose_truth;
    const Pose2D pose{fp.x_m, fp.y_m, DegToRad(fp.yaw_deg)};
    const Eigen::Isometry3d to_world = RobotToWorld(pose);
    const HeadRays rays(truth, pair.head);
    const Eigen::Vector3d centre = to_world * rays.centre_robot();
    for (const MagnifiedPoint& m : pair.result.points) {
      if (!(m.point_robot.z() >= min_height_m)) continue;
      ++out.points;
      const Eigen::Vector3d dir = (to_world.linear() * rays.RayRobot(m.pixel_second.x(), m.pixel_second.y())).normalized();
      const double t = FirstSurfaceDistanceM(prisms, centre, dir);
      if (!std::isfinite(t)) {
        ++out.without_truth;
        continue;
      }
      const double truth_m = (t * dir).head<2>().norm();
      const double sigma = m.depth_second_m > 0.0 ? m.sigma_m * m.range_second_m / m.depth_second_m : kNaN;
      out.samples.push_back({"magnification", "forward", pair.pair.second->id, truth_m, m.range_second_m, sigma});
    }
  }
  if (out.samples.empty()) out.not_measurable = "no forward pair gave a point above the floor with a true distance";
  return out;
}

}  // namespace rovio
