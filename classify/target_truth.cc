#include "classify/target_truth.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/camera_model.h"
#include "core/error.h"

namespace rovio {
namespace {

constexpr double kConeMiddleM = 0.12;  // where the colours set aims at a cone (docs/synthetic_world.md)

const Json& Landmarks(const Dataset& dataset) {
  static const Json kNone = Json::array();
  const Json& truth = dataset.scene_truth;
  if (!truth.is_object()) return kNone;
  if (truth.contains("colors_world") && truth["colors_world"].contains("landmarks"))
    return truth["colors_world"]["landmarks"];
  return truth.contains("landmarks") ? truth["landmarks"] : kNone;
}

}  // namespace

std::vector<TargetTruthMatch> MatchTargetsToTruth(const Dataset& dataset, const TargetFinder& finder) {
  const Json& landmarks = Landmarks(dataset);
  const RobotParams& params = finder.params();
  const CameraModel camera(params.camera, params.width, params.height);
  std::vector<TargetTruthMatch> matches;
  for (const Frame* frame : dataset.FramesOfSet("colors")) {
    if (!frame->pose_truth || !frame->head || landmarks.empty()) continue;
    const std::string path = dataset.PathOf(frame->image);
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(path, "", "cannot read image (not an image file, or damaged)");
    const TargetFindingResult result = finder.Find(image, *frame->head);
    const Pose2D pose{frame->pose_truth->x_m, frame->pose_truth->y_m, DegToRad(frame->pose_truth->yaw_deg)};
    const Eigen::Isometry3d world_to_robot = RobotToWorld(pose).inverse();
    const Eigen::Isometry3d robot_to_camera = CameraToRobot(params.head(*frame->head)).inverse();

    std::vector<TargetTruthMatch> here;
    std::vector<int> blob_of;  // per match: the blob index covering its middle, -1 none
    for (const Json& landmark : landmarks) {
      TargetTruthMatch m;
      m.frame = frame->id;
      m.split = frame->split.value_or("");
      m.head = HeadName(*frame->head);
      m.label = landmark.value("label", "");
      m.object = landmark.value("object", -1);
      const bool tag = landmark.contains("normal");
      if (tag) {  // a tag on a face turned away from the camera is not in view
        const Eigen::Vector3d centre_world =
            RobotToWorld(pose) * CameraToRobot(params.head(*frame->head)).translation();
        const Eigen::Vector2d to_camera =
            centre_world.head<2>() - Eigen::Vector2d(landmark["x_m"].get<double>(), landmark["y_m"].get<double>());
        if (to_camera.dot(Eigen::Vector2d(landmark["normal"][0].get<double>(), landmark["normal"][1].get<double>())) <=
            0.0)
          continue;
      }
      const Eigen::Vector3d world(landmark["x_m"].get<double>(), landmark["y_m"].get<double>(),
                                  tag ? landmark["z_m"].get<double>() : 0.0);
      m.truth_m = world_to_robot * world;
      m.truth_distance_m = m.truth_m.head<2>().norm();
      const Eigen::Vector3d middle = robot_to_camera * (m.truth_m + Eigen::Vector3d(0, 0, tag ? 0.0 : kConeMiddleM));
      if (middle.z() <= 0.05) continue;
      const Eigen::Vector2d px = camera.Project(middle);
      const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
      if (u < 0 || v < 0 || u >= image.cols || v >= image.rows) continue;
      const int id = result.blob_ids.at<int>(v, u) - 1;
      const bool same_class = id >= 0 && result.targets[id].blob.class_name == m.label;
      here.push_back(m);
      blob_of.push_back(same_class ? id : -1);
    }
    // A blob covering two landmarks' middles shows the nearer one; the other is hidden behind it.
    for (size_t i = 0; i < here.size(); ++i) {
      for (size_t j = 0; j < here.size(); ++j) {
        if (i != j && blob_of[i] >= 0 && blob_of[i] == blob_of[j] &&
            here[j].truth_distance_m < here[i].truth_distance_m) {
          blob_of[i] = -2;
        }
      }
    }
    for (size_t i = 0; i < here.size(); ++i) {
      TargetTruthMatch& m = here[i];
      if (blob_of[i] >= 0) {
        const Target& t = result.targets[blob_of[i]];
        m.found = true;
        m.located = t.located;
        m.problem = t.problem;
        const Blob& b = t.blob;
        m.touches_border = b.touches_left || b.touches_right || b.touches_top || b.touches_bottom;
        if (t.located) {
          m.estimate_m = t.position_m;
          m.error_m = (t.position_m.head<2>() - m.truth_m.head<2>()).norm();
          m.error_z_m = t.position_m.z() - m.truth_m.z();
        }
      } else {
        m.problem = blob_of[i] == -2 ? "hidden behind a nearer target" : "no blob of its class covers its middle";
      }
      matches.push_back(m);
    }
  }
  return matches;
}

TargetTruthSummary SummarizeTargetTruth(const std::vector<TargetTruthMatch>& matches, double range_m) {
  TargetTruthSummary s;
  double sum = 0.0;
  for (const TargetTruthMatch& m : matches) {
    ++s.landmarks;
    s.found += m.found;
    if (!m.located) continue;
    ++s.located;
    s.max_error_all_m = std::max(s.max_error_all_m, m.error_m);
    if (m.truth_distance_m <= range_m) {
      ++s.within_range;
      s.max_error_within_m = std::max(s.max_error_within_m, m.error_m);
      sum += m.error_m;
    }
  }
  s.mean_error_within_m = s.within_range ? sum / s.within_range : 0.0;
  return s;
}

Json TargetTruthToJson(const std::vector<TargetTruthMatch>& matches, double range_m) {
  Json list = Json::array();
  for (const TargetTruthMatch& m : matches) {
    list.push_back({{"frame", m.frame},
                    {"split", m.split},
                    {"head", m.head},
                    {"class", m.label},
                    {"object", m.object},
                    {"truth_m", {m.truth_m.x(), m.truth_m.y(), m.truth_m.z()}},
                    {"truth_distance_m", m.truth_distance_m},
                    {"found", m.found},
                    {"located", m.located},
                    {"touches_border", m.touches_border},
                    {"problem", m.located ? Json(nullptr) : Json(m.problem)},
                    {"estimate_m",
                     m.located ? Json::array({m.estimate_m.x(), m.estimate_m.y(), m.estimate_m.z()}) : Json(nullptr)},
                    {"error_m", NumberOrNull(m.error_m)},
                    {"error_z_m", NumberOrNull(m.error_z_m)}});
  }
  Json by_class = Json::object();
  std::map<std::string, std::vector<TargetTruthMatch>> per;
  for (const TargetTruthMatch& m : matches) per[m.label].push_back(m);
  per["all"] = matches;
  for (const auto& [name, ms] : per) {
    const TargetTruthSummary s = SummarizeTargetTruth(ms, range_m);
    by_class[name] = {{"in_view", s.landmarks},
                      {"found", s.found},
                      {"located", s.located},
                      {"located_within_range", s.within_range},
                      {"max_error_within_range_m", s.max_error_within_m},
                      {"mean_error_within_range_m", s.mean_error_within_m},
                      {"max_error_all_m", s.max_error_all_m}};
  }
  return {{"range_m", range_m}, {"summary", by_class}, {"matches", list}};
}

}  // namespace rovio
