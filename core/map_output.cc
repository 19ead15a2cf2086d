#include "core/map_output.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/ros_map.h"

namespace rovio {
namespace {

// To the micrometre (scan.json stays readable), or null.
Json RoundedOrNull(double x) { return std::isfinite(x) ? Json(std::round(x * 1e6) / 1e6) : Json(nullptr); }

Json PoseJson(const Pose2D& pose) {
  return {{"x_m", RoundedOrNull(pose.x_m)}, {"y_m", RoundedOrNull(pose.y_m)},
          {"yaw_deg", RoundedOrNull(std::remainder(RadToDeg(pose.yaw_rad), 360.0))}};
}

// BGR colour of a target class on the map.
cv::Scalar TargetColour(const std::string& class_name) {
  if (class_name == "cone") return {0, 140, 255};
  if (class_name == "tag") return {60, 220, 60};
  return {220, 120, 40};
}

}  // namespace

cv::Mat DrawMap(const MapResult& result, const Json& scene_truth, int pixels_per_cell) {
  const GridGeometry& g = result.grid.geometry();
  const cv::Mat1b states = result.grid.States();
  const int k = std::max(1, pixels_per_cell);
  cv::Mat image(g.rows * k, g.cols * k, CV_8UC3, cv::Scalar(160, 160, 160));
  // Image rows grow downwards, world y upwards: the top row is max y.
  const auto to_pixel = [&](const Eigen::Vector2d& xy) {
    return cv::Point2d((xy.x() - g.origin_x_m) / g.cell_m * k, (g.origin_y_m + g.rows * g.cell_m - xy.y()) / g.cell_m * k);
  };
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const CellState s = static_cast<CellState>(states(r, c));
      if (s == CellState::kUnknown) continue;
      const cv::Scalar colour = s == CellState::kFree ? cv::Scalar(255, 255, 255) : cv::Scalar(20, 20, 20);
      cv::rectangle(image, cv::Rect(c * k, (g.rows - 1 - r) * k, k, k), colour, cv::FILLED);
    }
  }
  cv::Mat rays = image.clone();
  for (const StepResult& s : result.steps) {
    for (size_t i = 0; i < s.rays.size(); i += 4) {
      cv::line(rays, to_pixel(s.origin_world), to_pixel(s.rays[i].end_xy), cv::Scalar(230, 160, 90), 1, cv::LINE_AA);
    }
  }
  cv::addWeighted(rays, 0.35, image, 0.65, 0.0, image);
  if (scene_truth.is_object() && scene_truth.contains("obstacles")) {
    for (const Json& o : scene_truth["obstacles"]) {
      if (!o.value("touches_floor", true)) continue;
      std::vector<cv::Point> polygon;
      for (const Json& p : o["footprint"]) polygon.push_back(to_pixel({p[0].get<double>(), p[1].get<double>()}));
      cv::polylines(image, polygon, true, cv::Scalar(40, 170, 40), 1, cv::LINE_AA);
    }
  }
  for (const StepResult& s : result.steps) {
    const cv::Point2d p = to_pixel({s.pose.x_m, s.pose.y_m});
    const cv::Point2d tip = to_pixel({s.pose.x_m + 0.15 * std::cos(s.pose.yaw_rad), s.pose.y_m + 0.15 * std::sin(s.pose.yaw_rad)});
    cv::arrowedLine(image, p, tip, cv::Scalar(40, 40, 220), 1, cv::LINE_AA, 0, 0.25);
  }
  for (const StationResult& st : result.stations) {
    cv::circle(image, to_pixel({st.start.x_m, st.start.y_m}), 3 * k / 2 + 3, cv::Scalar(40, 40, 220), 2, cv::LINE_AA);
    cv::putText(image, "station " + std::to_string(st.station), to_pixel({st.start.x_m + 0.1, st.start.y_m - 0.1}),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(40, 40, 220), 1, cv::LINE_AA);
  }
  // Targets: a filled disc per map target in its class's colour (orange cone,
  // green tag, blue otherwise), its sightings as dots, and its name.
  for (const TargetSighting& t : result.sightings) {
    cv::circle(image, to_pixel(t.world_m.head<2>()), 1, TargetColour(t.class_name), cv::FILLED, cv::LINE_AA);
  }
  for (const MapTarget& t : result.targets) {
    const cv::Point2d p = to_pixel(t.position_m.head<2>());
    cv::circle(image, p, k + 3, TargetColour(t.class_name), cv::FILLED, cv::LINE_AA);
    cv::circle(image, p, k + 3, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(image, t.class_name, p + cv::Point2d(k + 5, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  // Scale bar: 1 m.
  const int bar = static_cast<int>(std::lround(1.0 / g.cell_m * k));
  cv::line(image, {10, image.rows - 12}, {10 + bar, image.rows - 12}, cv::Scalar(0, 0, 0), 2);
  cv::putText(image, "1 m", {14 + bar, image.rows - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  PutLegendLine(image, "black occupied, white free, grey unknown, green truth, red poses", 18, cv::Scalar(0, 0, 0));
  return image;
}

void PutLegendLine(cv::Mat& image, const std::string& text, int baseline_y, const cv::Scalar& colour, double scale) {
  int baseline = 0;
  const int width = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
  const int room = image.cols - 20;  // 10 px either side
  if (width > room && room > 0) scale *= static_cast<double>(room) / width;
  cv::putText(image, text, {10, baseline_y}, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

Json ScanJson(const MapResult& result, const MapperOptions& options) {
  Json stations = Json::array();
  for (const StationResult& s : result.stations) {
    stations.push_back({{"station", s.station},
                        {"start", PoseJson(s.start)},
                        {"start_commanded", PoseJson(s.start_commanded)},
                        {"loop_residual_deg", RoundedOrNull(RadToDeg(s.loop_residual_rad))},
                        {"turns", s.turns},
                        {"rotation_fallbacks", s.rotation_fallbacks},
                        {"scan_matching",
                         {{"ok", s.icp.ok},
                          {"rms_m", RoundedOrNull(s.icp.rms_m)},
                          {"inlier_fraction", RoundedOrNull(s.icp.inlier_fraction)},
                          {"iterations", s.icp.iterations}}}});
  }
  Json steps = Json::array();
  for (const StepResult& s : result.steps) {
    Json segments = Json::array();
    for (size_t i = 0; i < s.segments.range_m.size(); ++i) {
      segments.push_back({{"bearing_deg", RoundedOrNull(RadToDeg(s.segments.bearing_rad[i]))},
                          {"range_m", RoundedOrNull(s.segments.range_m[i])},
                          {"sigma_m", RoundedOrNull(s.segments.sigma_m[i])},
                          {"methods", s.segments.methods_used.empty() ? 0 : s.segments.methods_used[i]}});
    }
    Json step = {{"station", s.station},
                 {"step", s.step},
                 {"pose", PoseJson(s.pose)},
                 {"rotation_to_next",
                  {{"source", s.rotation_source},
                   {"yaw_deg", RoundedOrNull(RadToDeg(s.rotation.yaw_rad))},
                   {"ok", s.rotation.ok},
                   {"inliers", s.rotation.inliers},
                   {"spread_deg", RoundedOrNull(RadToDeg(s.rotation.spread_rad))},
                   {"response", RoundedOrNull(s.rotation.response)},
                   {"reason", s.rotation.reason}}},
                 {"segments", segments},
                 {"rays", static_cast<int>(s.rays.size())}};
    if (s.truth) step["pose_truth"] = {{"x_m", s.truth->x_m}, {"y_m", s.truth->y_m}, {"yaw_deg", s.truth->yaw_deg}};
    steps.push_back(step);
  }
  Json sightings = Json::array();
  for (const TargetSighting& t : result.sightings) {
    sightings.push_back({{"class", t.class_name},
                         {"station", t.station},
                         {"step", t.step},
                         {"head", HeadName(t.head)},
                         {"method", t.method},
                         {"distance_m", t.distance_m},
                         {"x_m", t.world_m.x()},
                         {"y_m", t.world_m.y()},
                         {"z_m", t.world_m.z()}});
  }
  Json targets = Json::array();
  for (const MapTarget& t : result.targets) {
    targets.push_back({{"class", t.class_name},
                       {"x_m", t.position_m.x()},
                       {"y_m", t.position_m.y()},
                       {"z_m", t.position_m.z()},
                       {"sightings", t.sightings},
                       {"spread_m", t.spread_m}});
  }
  return {{"format", "rovio-scan"},
          {"version", 1},
          {"options",
           {{"obstacles", options.obstacles == ObstacleMethod::kEdges ? "edges" : "floor"},
            {"models", options.models == RangeModels::kCurves ? "curves" : "geometric"},
            {"rotation", options.commanded_rotation ? "commanded" : RotationMethodName(options.rotation.method)},
            {"oracle", options.oracle},
            {"scan_matching", options.scan_matching},
            {"head_check", options.head_check},
            {"weak_edges", options.weak_edges.enabled},
            {"turn_window_deg", options.turn_window_deg},
            {"seen_floor", options.seen_floor.enabled},
            {"free_margin_sigmas", options.free_margin_sigmas},
            {"free_lateral_m", options.free_lateral_m},
            {"hit_lateral_m", options.hit_lateral_m},
            {"uprights", options.weak_edges.uprights.enabled},
            {"cell_m", options.cell_m},
            {"max_range_m", options.max_range_m}}},
          {"stations", stations},
          {"steps", steps},
          {"targets", targets},
          {"target_sightings", sightings}};
}

void WriteMapOutputs(const std::string& out_dir, const MapResult& result, const MapperOptions& options,
                     const Json& scene_truth, const Json& scan_extras) {
  namespace fs = std::filesystem;
  std::error_code error;
  fs::create_directories(out_dir, error);
  if (error) throw InputError(out_dir, "", "cannot create the output folder: " + error.message());
  // Everything is computed before the first file is written.
  std::vector<uchar> png;
  cv::imencode(".png", DrawMap(result, scene_truth), png);
  Json scan_json = ScanJson(result, options);
  if (scan_extras.is_object()) {
    for (const auto& [key, value] : scan_extras.items()) scan_json[key] = value;
  }
  const std::string scan = scan_json.dump(1) + "\n";
  SaveRosMap((fs::path(out_dir) / "map.yaml").string(), result.grid);
  WriteFileAtomic((fs::path(out_dir) / "map.png").string(), std::string(png.begin(), png.end()));
  WriteFileAtomic((fs::path(out_dir) / "scan.json").string(), scan);
}

}  // namespace rovio
