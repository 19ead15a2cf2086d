#pragma once

// Ray caster of the Rovio camera in a synthetic scene. Pinhole with OpenCV
// distortion, supersampled, textured surfaces, contact shadows at obstacle
// bases and under raised furniture, per-frame light and exposure, vignetting and
// sensor noise. Besides the image it gives per-class masks and the exact column
// truth (where the visible floor ends in each column, and how far that is).

#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "core/camera_model.h"
#include "core/dataset.h"
#include "core/robot_params.h"
#include "datasets/scene.h"

namespace rovio {

struct ShapeGeometry;

struct FrameLight {
  double exposure = 1.0;
  cv::Vec3f tint = cv::Vec3f(1.0f, 1.0f, 1.0f);
  Eigen::Vector3d direction = Eigen::Vector3d(0.3, 0.2, -1.0).normalized();  // light travel
};

// A frame's light as `rovio synth` draws it: exposure, tint and light direction
// jittered around the scene's lighting by `spread` times its jitters
// (docs/synthetic_world.md, per-frame light).
FrameLight SampleFrameLight(const SceneLighting& lighting, std::mt19937_64& rng, double spread);

struct RenderOptions {
  int supersample = 2;        // samples per pixel along each axis
  bool sensor_effects = true;  // noise and lens blur (off for --clean)
  double read_noise = 2.0;     // sensor noise, 8-bit units
  double shot_noise = 0.05;    // variance per 8-bit unit of signal
  double vignetting = 0.25;    // relative darkening at the image corners
  bool masks = false;          // per-class masks
  bool column_truth = true;
};

struct RenderedFrame {
  cv::Mat image;                          // CV_8UC3, BGR
  std::map<std::string, cv::Mat> masks;   // class -> CV_8UC1 0/255
  ColumnTruth truth;
};

// Makes the procedural textures of the materials `scene` uses (deterministic in
// `seed`; each material's from its own name) and gives each shape its own
// texture offset.
void PrepareSceneTextures(Scene& scene, uint64_t seed);

class Renderer {
 public:
  // `scene` should have its textures prepared; missing ones are made with seed 0.
  explicit Renderer(Scene scene);
  ~Renderer();

  RenderedFrame Render(const RobotParams& params, Head head, const Pose2D& robot_pose,
                       const FrameLight& light, const RenderOptions& options,
                       uint64_t noise_seed) const;

  const Scene& scene() const { return scene_; }

  struct RayMap;
  struct FrameContext;

 private:
  // Ray maps are shared by all renderers of the process (one per camera, head and
  // supersampling), since computing one takes longer than rendering a frame.
  static std::shared_ptr<const RayMap> Rays(const RobotParams& params, Head head, int supersample);

  Scene scene_;
  cv::Mat1f floor_shading_;  // multiplies floor light: contact and under-furniture shadows
  Eigen::Vector2d floor_origin_;
  double floor_cell_m_ = 0.01;
  std::vector<std::vector<Eigen::Vector2d>> footprints_;  // per shape, convex, floor plan
  std::vector<ShapeGeometry> geometry_;
};

}  // namespace rovio
