#include "datasets/synth.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/camera_model.h"
#include "core/dataset.h"
#include "datasets/builtin_data.h"
#include "datasets/calibration_placement.h"
#include "datasets/renderer.h"

namespace rovio {
namespace fs = std::filesystem;
namespace {

// One frame to render and write.
struct Job {
  Frame frame;
  std::shared_ptr<const Renderer> renderer;
  const RobotParams* robot = nullptr;
  Head head = Head::kDown;
  Pose2D pose;
  FrameLight light;
  RenderOptions options;
  uint64_t noise_seed = 0;
  bool write_truth = true;
};

struct Plan {
  std::vector<Job> jobs;
  uint64_t set_seed = 0;  // the current set's own seed: noise seeds don't depend on other sets
  size_t set_first_job = 0;
  Dataset dataset;
  SynthSummary summary;
};

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

double Normal(std::mt19937_64& rng, double sigma) {
  return sigma > 0.0 ? std::normal_distribution<double>(0.0, sigma)(rng) : 0.0;
}

double Round6(double x) { return std::round(x * 1e6) / 1e6; }

// Sensor-noise seed of the next job: from the set's seed and the job's index in its set.
uint64_t NoiseSeed(const Plan& plan) {
  return plan.set_seed * 0x9E3779B97F4A7C15ull + (plan.jobs.size() - plan.set_first_job) + 1;
}

std::string FrameId(const std::string& prefix, int index, const char* head) {
  std::ostringstream id;
  id << prefix << '_' << std::setw(3) << std::setfill('0') << index;
  if (head) id << '_' << head;
  return id.str();
}

bool SceneHasClasses(const Scene& scene) {
  for (const Shape& s : scene.shapes) {
    if (!scene.materials[s.material].mask_class.empty()) return true;
    for (const Decal& d : s.decals) {
      if (!scene.materials[d.material].mask_class.empty()) return true;
    }
  }
  return false;
}

std::vector<std::string> SceneClasses(const Scene& scene) {
  std::vector<std::string> classes;
  for (const Material& m : scene.materials) {
    if (!m.mask_class.empty() && std::find(classes.begin(), classes.end(), m.mask_class) == classes.end()) {
      classes.push_back(m.mask_class);
    }
  }
  return classes;
}

// A scene with the world's materials (textures shared) and other objects.
Scene SceneWithObjects(const Scene& base, const Json& objects, const std::string& name) {
  Json json = base.source;
  json["objects"] = objects;
  json["name"] = name;
  json.erase("scan");
  Scene scene = SceneFromJson(json, base.file);
  for (Material& m : scene.materials) {
    const int i = base.FindMaterial(m.name);
    if (i >= 0) m.map = base.materials[i].map;
  }
  return scene;
}

void PlanCalibration(const Scene& world, const RobotParams& robot, const SynthOptions& options,
                     std::mt19937_64& rng, Plan& plan, const RenderOptions& render) {
  // The obstacle faces the robot square on; the distance grid is that of the down head.
  const std::vector<double>& distances = SynthCalibrationDistancesM();
  const Json room = {{"type", "room"}, {"x_m", {-1.5, 7.0}}, {"y_m", {-3.0, 3.0}}, {"height_m", 2.4},
                     {"material", world.FindMaterial("wall_paint") >= 0 ? "wall_paint" : "wall_white"}};
  for (size_t i = 0; i < distances.size(); ++i) {
    const bool board = i % 2 == 0;
    const double face_x = robot.down.forward_m + distances[i];
    const double depth = board ? 0.05 : 0.4;
    Json target = {{"type", "box"},
                   {"label", board ? "board" : "box"},
                   {"center", {face_x + depth / 2.0, 0.0}},
                   {"size_m", {depth, board ? 1.2 : 0.8, board ? 0.6 : 0.4}},
                   {"material", board ? "foam_white" : "cardboard"}};
    auto renderer = std::make_shared<const Renderer>(
        SceneWithObjects(world, Json::array({room, target}), world.name + "-calibration"));
    const std::string split = i % 3 == 2 ? "test" : "train";
    for (Head head : {Head::kDown, Head::kUp}) {
      Job job;
      job.renderer = renderer;
      job.robot = &robot;
      job.head = head;
      job.light = SampleFrameLight(world.lighting, rng, 1.0);
      job.options = render;
      job.noise_seed = NoiseSeed(plan);
      job.frame.id = FrameId("calib", static_cast<int>(i), HeadName(head));
      job.frame.set = "calibration";
      job.frame.head = head;
      job.frame.distance_m = Round6(face_x - robot.head(head).forward_m);
      job.frame.obstacle = board ? "board" : "box";
      job.frame.step = static_cast<int>(i);
      job.frame.pose_truth = FramePose{};
      job.frame.split = split;
      plan.jobs.push_back(job);
    }
  }
  plan.summary.calibration_distances = static_cast<int>(distances.size());
}

void PlanChessboard(const Scene& world, const RobotParams& robot, const SynthOptions& options,
                    std::mt19937_64& rng, Plan& plan, const RenderOptions& render) {
  const Board board;  // 9 x 6 inner corners, 25 mm
  plan.dataset.board = board;
  const Head head = Head::kUp;  // higher above the floor: more room for the board
  constexpr int kPoses = 28;
  for (int pose = 0; pose < kPoses; ++pose) {
    const std::optional<ChessboardHold> hold = SampleChessboardHold(robot, head, board, pose, kPoses, 10.0, rng);
    if (!hold) throw InputError(world.file, "", "no chessboard pose fits this robot's view");
    // The robot stands at the world's origin: its frame is the world's.
    Shape panel = ChessboardPanel(board.cols, board.rows, board.square_m, hold->origin, hold->axis_u, hold->axis_v);
    Scene scene = world;
    panel.object = scene.AddObject("chessboard", "panel");
    panel.material = scene.FindMaterial("chessboard");
    if (panel.material < 0) throw InputError(world.file, "materials", "the chessboard set needs a \"chessboard\" material");
    scene.shapes.push_back(panel);
    Job job;
    job.renderer = std::make_shared<const Renderer>(std::move(scene));
    job.robot = &robot;
    job.head = head;
    job.light = SampleFrameLight(world.lighting, rng, 0.5);
    job.options = render;
    job.options.supersample = std::max(4, render.supersample);  // crisp corners
    job.noise_seed = NoiseSeed(plan);
    job.frame.id = FrameId("board", pose, nullptr);
    job.frame.set = "chessboard";
    job.frame.head = head;
    job.frame.pose_truth = FramePose{};
    job.write_truth = false;
    plan.jobs.push_back(job);
  }
}

void PlanScan(const std::shared_ptr<const Renderer>& renderer, const RobotParams& robot,
              const SynthOptions& options, std::mt19937_64& rng, Plan& plan, const RenderOptions& render) {
  const Scene& world = renderer->scene();
  const ScanPlan& scan = world.scan;
  Pose2D pose;  // station 0 step 0 is the world origin
  const int stations = 1 + static_cast<int>(scan.moves.size());
  for (int station = 0; station < stations; ++station) {
    std::optional<CommandedMove> move;
    if (station > 0) {
      // Finish the turn, then the commanded move: turn, then drive, both with noise.
      const Eigen::Vector2d m = scan.moves[station - 1];
      move = CommandedMove{m.x(), m.y()};
      // The closing turn of the last station's scan (back to about its first heading) ...
      pose.yaw_rad += DegToRad(scan.step_deg + Normal(rng, scan.yaw_noise_deg));
      // ... then the move. A real robot would stop at an obstacle: draw the noise
      // again while the noisy move would end inside one.
      Pose2D moved;
      bool clear = false;
      for (int attempt = 0; attempt < 50 && !clear; ++attempt) {
        moved = pose;
        moved.yaw_rad += DegToRad(m.y() + Normal(rng, scan.move_yaw_noise_deg));
        const double forward = m.x() * (1.0 + Normal(rng, scan.move_noise_fraction));
        moved.x_m += forward * std::cos(moved.yaw_rad);
        moved.y_m += forward * std::sin(moved.yaw_rad);
        clear = FloorClearanceM(world, {moved.x_m, moved.y_m}) >= 0.15;
      }
      if (!clear) {
        throw InputError(world.file, "scan.moves[" + std::to_string(station - 1) + "]",
                         "the move takes the robot into an obstacle or a wall");
      }
      pose = moved;
    }
    for (int step = 0; step < scan.steps; ++step) {
      double commanded = 0.0;
      if (step > 0) {
        commanded = scan.step_deg;
        // As the second paper saw: a turn command is sometimes lost altogether.
        if (Uniform(rng, 0.0, 1.0) < scan.missed_turn_probability) {
          ++plan.summary.missed_turns;
        } else {
          pose.yaw_rad += DegToRad(commanded + Normal(rng, scan.yaw_noise_deg));
        }
      }
      const FrameLight light = SampleFrameLight(world.lighting, rng, 0.5);
      for (Head head : {Head::kDown, Head::kUp}) {
        Job job;
        job.renderer = renderer;
        job.robot = &robot;
        job.head = head;
        job.pose = pose;
        job.light = light;
        job.options = render;
        job.noise_seed = NoiseSeed(plan);
        std::ostringstream id;
        id << "scan_s" << station << "_k" << std::setw(2) << std::setfill('0') << step << '_' << HeadName(head);
        job.frame.id = id.str();
        job.frame.set = "scan";
        job.frame.head = head;
        job.frame.station = station;
        job.frame.step = step;
        job.frame.commanded_yaw_deg = commanded;
        if (step == 0 && move) job.frame.commanded_move = move;
        double yaw_deg = std::remainder(RadToDeg(pose.yaw_rad), 360.0);
        job.frame.pose_truth = FramePose{Round6(pose.x_m), Round6(pose.y_m), Round6(yaw_deg)};
        plan.jobs.push_back(job);
      }
    }
  }
  plan.summary.scan_stations = stations;
  plan.summary.scan_steps = scan.steps;
}

// The `forward` set: the scan's own poses (its jobs already planned), every
// forward_every-th step driven options.forward_m straight ahead. The light is
// the scan step's (the two images are seconds apart); the drive is exact (a
// "known distance": a real Rovio's odometry error would scale every range of
// the pair by one factor).
void PlanForward(const Scene& world, const SynthOptions& options, Plan& plan) {
  const size_t scan_jobs = plan.jobs.size();
  std::set<std::pair<int, int>> blocked;
  for (size_t i = 0; i < scan_jobs; ++i) {
    const Job scan = plan.jobs[i];
    if (scan.frame.set != "scan" || *scan.frame.step % options.forward_every != 0) continue;
    Pose2D pose = scan.pose;
    pose.x_m += options.forward_m * std::cos(pose.yaw_rad);
    pose.y_m += options.forward_m * std::sin(pose.yaw_rad);
    const std::pair<int, int> key(*scan.frame.station, *scan.frame.step);
    if (FloorClearanceM(world, {pose.x_m, pose.y_m}) < 0.15) {
      if (blocked.insert(key).second) ++plan.summary.forward_blocked;
      continue;
    }
    Job job = scan;
    job.pose = pose;
    job.noise_seed = NoiseSeed(plan);
    job.write_truth = false;
    std::ostringstream id;
    id << "fwd_s" << key.first << "_k" << std::setw(2) << std::setfill('0') << key.second << '_'
       << HeadName(scan.head);
    job.frame = Frame{};
    job.frame.id = id.str();
    job.frame.set = "forward";
    job.frame.head = scan.head;
    job.frame.station = key.first;
    job.frame.step = key.second;
    job.frame.commanded_move = CommandedMove{options.forward_m, 0.0};
    job.frame.pose_truth = FramePose{Round6(pose.x_m), Round6(pose.y_m),
                                     Round6(std::remainder(RadToDeg(pose.yaw_rad), 360.0))};
    plan.jobs.push_back(job);
    if (scan.head == Head::kDown) ++plan.summary.forward_pairs;
  }
}

void PlanColors(const std::shared_ptr<const Renderer>& renderer, const RobotParams& robot,
                const SynthOptions& options, std::mt19937_64& rng, Plan& plan, const RenderOptions& render) {
  const Scene& world = renderer->scene();
  const Json truth = SceneTruthJson(world);
  const Json& landmarks = truth["landmarks"];
  if (landmarks.empty()) throw InputError(world.file, "objects", "the colors set needs cones or tags");
  constexpr int kFrames = 40;
  const double half_fov = DegToRad(PinholeHfovDeg(robot.camera.fx, robot.width)) / 2.0;
  const CameraModel camera(robot.camera, robot.width, robot.height);
  for (int f = 0; f < kFrames; ++f) {
    Pose2D pose;
    Head head = Head::kDown;
    bool found = false;
    for (int attempt = 0; attempt < 5000 && !found; ++attempt) {
      const Json& target = landmarks[std::uniform_int_distribution<size_t>(0, landmarks.size() - 1)(rng)];
      const Eigen::Vector2d t(target["x_m"].get<double>(), target["y_m"].get<double>());
      const double distance = std::exp(Uniform(rng, std::log(0.3), std::log(3.0)));
      double heading = Uniform(rng, -kPi, kPi);
      if (target.contains("normal")) {  // a tag is seen from in front of its face
        const double facing = std::atan2(target["normal"][1].get<double>(), target["normal"][0].get<double>());
        heading = facing + kPi + Uniform(rng, -1.0, 1.0);
      }
      const Eigen::Vector2d p = t - distance * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      if ((p.array() < world.bounds_min.array() + 0.2).any() || (p.array() > world.bounds_max.array() - 0.2).any()) continue;
      if (FloorClearanceM(world, p) < 0.2) continue;
      const Pose2D candidate{p.x(), p.y(), heading + Uniform(rng, -0.7, 0.7) * half_fov};
      // The target's middle must project well inside the image of the chosen head.
      const Head candidate_head = Uniform(rng, 0.0, 1.0) < 0.5 ? Head::kDown : Head::kUp;
      const double z = target.contains("normal") ? target["z_m"].get<double>() : 0.12;
      const Eigen::Vector3d in_camera = (RobotToWorld(candidate) * CameraToRobot(robot.head(candidate_head))).inverse() *
                                        Eigen::Vector3d(t.x(), t.y(), z);
      if (in_camera.z() < 0.2) continue;
      const Eigen::Vector2d px = camera.Project(in_camera);
      if (px.x() < 40 || px.y() < 40 || px.x() > robot.width - 40 || px.y() > robot.height - 40) continue;
      pose = candidate;
      head = candidate_head;
      found = true;
    }
    if (!found) throw InputError(world.file, "objects", "no robot pose sees a cone or tag");
    Job job;
    job.renderer = renderer;
    job.robot = &robot;
    job.head = head;
    job.pose = pose;
    job.light = SampleFrameLight(world.lighting, rng, 2.0);  // the colours must hold up under other lights
    job.options = render;
    job.options.masks = true;
    job.noise_seed = NoiseSeed(plan);
    job.frame.id = FrameId("colors", f, nullptr);
    job.frame.set = "colors";
    job.frame.head = job.head;
    job.frame.pose_truth = FramePose{Round6(pose.x_m), Round6(pose.y_m), Round6(std::remainder(RadToDeg(pose.yaw_rad), 360.0))};
    job.frame.split = f % 10 < 7 ? "train" : "test";
    ++(f % 10 < 7 ? plan.summary.colors_train : plan.summary.colors_test);
    plan.jobs.push_back(job);
  }
}

void CheckOutputFolder(const std::string& out_dir, bool force) {
  std::error_code error;
  if (!fs::exists(out_dir, error)) return;
  if (!fs::is_directory(out_dir, error)) throw InputError(out_dir, "", "exists and is not a folder");
  if (!fs::is_empty(out_dir, error) && !force) {
    throw InputError(out_dir, "", "output folder is not empty (use --force to replace it)");
  }
}

std::vector<uchar> EncodeImage(const cv::Mat& image, bool jpeg, int quality) {
  std::vector<uchar> bytes;
  if (jpeg) cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  else cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 3});
  return bytes;
}

void WriteBytes(const fs::path& path, const std::vector<uchar>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw InputError(path.string(), "", "write failed");
}

void RenderJob(Job& job, const fs::path& dir, const SynthOptions& options, const std::vector<std::string>& classes) {
  RenderedFrame rendered = job.renderer->Render(*job.robot, job.head, job.pose, job.light, job.options, job.noise_seed);
  const bool jpeg = !options.clean;
  job.frame.image = "images/" + job.frame.id + (jpeg ? ".jpg" : ".png");
  WriteBytes(dir / job.frame.image, EncodeImage(rendered.image, jpeg, options.jpeg_quality));
  if (job.options.masks) {
    for (const std::string& c : classes) {
      const auto it = rendered.masks.find(c);
      const cv::Mat mask = it != rendered.masks.end() ? it->second : cv::Mat(rendered.image.size(), CV_8UC1, cv::Scalar(0));
      job.frame.masks[c] = "masks/" + job.frame.id + "." + c + ".png";
      WriteBytes(dir / job.frame.masks[c], EncodeImage(mask, false, 0));
    }
  }
  if (job.write_truth) {
    rendered.truth.frame = job.frame.id;
    for (double& x : rendered.truth.row_px) x = Round6(x);
    for (double& x : rendered.truth.range_m) x = Round6(x);
    for (double& x : rendered.truth.bearing_deg) x = Round6(x);
    job.frame.truth_columns = "truth/" + job.frame.id + ".columns.json";
    const std::string text = ColumnTruthToJson(rendered.truth).dump() + "\n";
    WriteBytes(dir / *job.frame.truth_columns, std::vector<uchar>(text.begin(), text.end()));
  }
}

void RunJobs(std::vector<Job>& jobs, const fs::path& dir, const SynthOptions& options,
             const std::vector<std::string>& classes) {
  const int threads = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  std::atomic<size_t> next{0}, done{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&]() {
    for (size_t i = next++; i < jobs.size(); i = next++) {
      try {
        RenderJob(jobs[i], dir, options, classes);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = jobs.size();
      }
      const size_t finished = ++done;
      if (!options.quiet && (finished % 20 == 0 || finished == jobs.size())) {
        std::lock_guard<std::mutex> lock(error_mutex);
        std::cerr << "synth: rendered " << finished << "/" << jobs.size() << " frames\n";
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

RobotParams LoadRobot(const std::string& name_or_path) {
  const std::string text = BuiltinRobotJson(name_or_path);
  if (!text.empty()) {
    const std::string origin = "builtin:" + name_or_path;
    return RobotParamsFromJson(ParseJsonText(text, origin), origin);
  }
  return LoadRobotParams(name_or_path);
}

SynthSummary Synthesize(const std::string& out_dir, const SynthOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  for (const std::string& set : options.sets) {
    if (!kSynthSets.count(set) && !kSynthOptionalSets.count(set)) {
      throw InputError("", "--sets", "unknown set \"" + set + "\" (expected calibration|chessboard|scan|colors|forward)");
    }
  }
  if (options.sets.empty()) throw InputError("", "--sets", "no set to render");
  if (options.sets.count("forward") && !options.sets.count("scan")) {
    throw InputError("", "--sets", "the forward set drives from the scan's steps: add scan");
  }
  if (!(options.forward_m >= 0.01 && options.forward_m <= 2.0)) {
    throw InputError("", "--forward-m", "value " + std::to_string(options.forward_m) + " is outside [0.01, 2]");
  }
  if (options.forward_every < 1) {
    throw InputError("", "--forward-every", "value " + std::to_string(options.forward_every) + " must be >= 1");
  }
  CheckOutputFolder(out_dir, options.force);

  RobotParams robot = LoadRobot(options.robot);
  if (options.clean) robot.camera.distortion = {0, 0, 0, 0, 0};
  robot.hfov_deg = PinholeHfovDeg(robot.camera.fx, robot.width);
  robot.sections["source"] = {{"kind", "synthetic truth"}, {"robot", options.robot}, {"clean", options.clean}};

  Scene world = LoadWorld(options.world);
  PrepareSceneTextures(world, options.seed);
  auto world_renderer = std::make_shared<const Renderer>(world);
  std::shared_ptr<const Renderer> colors_renderer = world_renderer;
  std::string colors_world = world.name;
  if (options.sets.count("colors") && !SceneHasClasses(world)) {
    Scene arena = LoadWorld("arena");  // the cone arena, for a world without targets
    PrepareSceneTextures(arena, options.seed);
    colors_world = arena.name;
    colors_renderer = std::make_shared<const Renderer>(std::move(arena));
  }

  RenderOptions render;
  render.sensor_effects = !options.clean;
  Plan plan;
  std::mt19937_64 rng(options.seed);
  // Each set draws from its own stream (drawn whether or not the set is
  // rendered), so the frames of one set do not depend on which others are asked for.
  std::map<std::string, uint64_t> set_seeds;
  for (const char* set : {"calibration", "chessboard", "scan", "colors"}) set_seeds[set] = rng();
  const auto begin_set = [&](const std::string& set) {
    plan.set_seed = set_seeds[set];
    plan.set_first_job = plan.jobs.size();
    return std::mt19937_64(set_seeds[set]);
  };
  if (options.sets.count("calibration")) {
    std::mt19937_64 r = begin_set("calibration");
    PlanCalibration(world, robot, options, r, plan, render);
  }
  if (options.sets.count("chessboard")) {
    std::mt19937_64 r = begin_set("chessboard");
    PlanChessboard(world, robot, options, r, plan, render);
  }
  if (options.sets.count("scan")) {
    std::mt19937_64 r = begin_set("scan");
    PlanScan(world_renderer, robot, options, r, plan, render);
  }
  if (options.sets.count("colors")) {
    std::mt19937_64 r = begin_set("colors");
    PlanColors(colors_renderer, robot, options, r, plan, render);
  }
  if (options.sets.count("forward")) {
    // Its own stream, drawn after the others': the four sets' frames do not change.
    set_seeds["forward"] = std::mt19937_64(set_seeds["colors"] ^ 0xF0F0F0F0F0F0F0F0ull)();
    begin_set("forward");
    PlanForward(world, options, plan);
  }

  const fs::path final_dir = fs::path(out_dir);
  const fs::path temp = final_dir.string() + ".partial-" + std::to_string(getpid());
  RemoveStaleStagingFolders(final_dir.string());  // what a killed run left (docs/outputs.md)
  std::error_code ignored;
  fs::remove_all(temp, ignored);
  try {
    for (const char* sub : {"images", "masks", "truth"}) {
      std::error_code error;
      fs::create_directories(temp / sub, error);
      if (error) throw InputError(out_dir, "", "cannot create the output folder: " + error.message());
    }
    RunJobs(plan.jobs, temp, options, SceneClasses(colors_renderer->scene()));
    Dataset& dataset = plan.dataset;
    dataset.dir = temp.string();
    dataset.name = world.name + "-" + robot.robot;
    dataset.truth_params = "robot_truth.params.json";
    for (Job& job : plan.jobs) dataset.frames.push_back(job.frame);
    dataset.scene_truth = SceneTruthJson(world);
    if (colors_renderer != world_renderer) dataset.scene_truth["colors_world"] = SceneTruthJson(colors_renderer->scene());
    dataset.generator = {{"tool", "rovio synth"},
                         {"world", options.world},
                         {"colors_world", colors_world},
                         {"robot", options.robot},
                         {"seed", options.seed},
                         {"clean", options.clean},
                         {"jpeg_quality", options.clean ? 0 : options.jpeg_quality},
                         {"sets", std::vector<std::string>(options.sets.begin(), options.sets.end())}};
    if (options.sets.count("forward")) {
      dataset.generator["forward_m"] = options.forward_m;
      dataset.generator["forward_every"] = options.forward_every;
    }
    SaveRobotParams((temp / "robot_truth.params.json").string(), robot);
    SaveManifest(dataset);
    ReplaceFolder(temp.string(), final_dir.string());  // atomic swap: OUT never disappears
  } catch (...) {
    fs::remove_all(temp, ignored);
    throw;
  }

  SynthSummary& summary = plan.summary;
  summary.out_dir = out_dir;
  summary.world = world.name;
  summary.colors_world = colors_world;
  summary.robot = robot.robot;
  for (const Job& job : plan.jobs) ++summary.frames_per_set[job.frame.set];
  summary.frames = static_cast<int>(plan.jobs.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::string FormatSynthSummary(const SynthSummary& s) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "rovio synth: " << s.frames << " frames in " << s.out_dir << " (world " << s.world << ", robot "
      << s.robot << ") in " << s.seconds << " s\n";
  for (const auto& [set, count] : s.frames_per_set) {
    out << "  " << std::left << std::setw(12) << set << std::right << std::setw(4) << count << " frames";
    if (set == "calibration") out << "  (" << s.calibration_distances << " distances 0.10-3.50 m, both heads, board and box)";
    if (set == "chessboard") out << "  (9x6 inner corners, 25 mm squares, head up)";
    if (set == "scan") {
      out << "  (" << s.scan_stations << " stations x " << s.scan_steps << " steps x 2 heads, " << s.missed_turns
          << " lost turns)";
    }
    if (set == "forward") {
      out << "  (" << s.forward_pairs << " headings driven straight ahead, both heads";
      if (s.forward_blocked > 0) out << ", " << s.forward_blocked << " blocked by an obstacle";
      out << ")";
    }
    if (set == "colors") out << "  (world " << s.colors_world << ", " << s.colors_train << " train / " << s.colors_test << " test)";
    out << "\n";
  }
  return out.str();
}

}  // namespace rovio
