#pragma once

// The synthetic world's scene: a scene description ("rovio-scene", version 1,
// docs/scene.md) parsed into materials and ray-castable shapes. Composite
// objects (walls of a room, chairs, desks, cones with their base) are expanded
// into boxes, vertical (truncated) cones and panels at parse time; each shape
// remembers the object it belongs to, which gives masks and ground truth.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "core/json_fields.h"

namespace rovio {

class Texture;  // datasets/texture.h

struct Material {
  std::string name;
  std::string texture = "plain";  // plain|carpet|wall|cardboard|ribbed|wood|fabric|metal|tiles|planks|chessboard
  std::vector<cv::Vec3f> colors;  // linear RGB in [0, 1]
  double texel_m = 0.004;         // size of one texture pixel on the surface
  double emissive = 0.0;          // fluorescence: light added regardless of shading
  double feature_density = 1.0;   // posters, labels, flecks per area (relative)
  std::string mask_class;         // "cone", "tag", ... or "" for background
  double baseboard_m = 0.08;      // wall: height of the baseboard (0: none)
  double tile_m = 0.30;           // tiles: grout line pitch
  double plank_m = 0.12;          // planks: plank width
  double grout_m = 0.004;         // tiles: grout width; planks: seam width
  bool is_chessboard = false;     // texture == "chessboard": drawn analytically
  std::shared_ptr<const Texture> map;  // built by PrepareScene; null for plain/chessboard
};

enum class ShapeKind { kBox, kConic, kPanel };

// A rectangle on a vertical face of a box (a tag): face 0..3 = +x, -x, +y, -y of
// the box's own frame; centred at (u_m along the face, z_m above the floor).
struct Decal {
  int face = 0;
  double u_m = 0.0;
  double z_m = 0.0;
  double width_m = 0.0;
  double height_m = 0.0;
  int material = 0;
};

struct Shape {
  ShapeKind kind = ShapeKind::kBox;
  int object = 0;    // index into Scene::objects
  int material = 0;  // index into Scene::materials
  // Box: centre on the floor plan, half sizes, yaw, vertical extent.
  // Conic: axis at `center`, radius_bottom at z0, radius_top at z1 (a cylinder when equal).
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_size = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
  double z0 = 0.0;
  double z1 = 0.0;
  double radius_bottom = 0.0;
  double radius_top = 0.0;
  bool capped = true;
  // Panel: a rectangle at any pose; origin corner, unit axes, extent.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  double width_m = 0.0;
  double height_m = 0.0;
  // Chessboard panels: squares and inner-corner counts.
  int board_cols = 0;
  int board_rows = 0;
  double square_m = 0.0;
  std::vector<Decal> decals;
  Eigen::Vector2d texture_offset = Eigen::Vector2d::Zero();  // per-shape, so textures don't repeat
};

// A flat patch lying on the floor (a rug): part of the floor, not an obstacle. It
// replaces the floor's material inside its rectangle, its border material in a
// band of border_m along the inside of its edge.
struct FloorPatch {
  int object = 0;  // index into Scene::objects
  int material = 0;
  int border_material = -1;  // -1: no border
  double border_m = 0.0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_size = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector2d texture_offset = Eigen::Vector2d::Zero();
};

struct SceneObject {
  std::string label;  // wall, box, cone, chair, desk, ...
  std::string type;   // the scene-file type it came from
};

struct SceneLighting {
  double ambient = 0.55;
  double diffuse = 0.45;
  Eigen::Vector3d direction = Eigen::Vector3d(0.3, 0.2, -1.0).normalized();  // light travel
  double exposure_jitter = 0.2;   // relative, per frame
  double tint_jitter = 0.04;      // relative per channel, per frame
  double direction_jitter_deg = 15.0;
  double contact_shadow = 0.45;   // darkening at an obstacle's base
  double contact_radius_m = 0.035;
  double under_shadow = 0.35;     // darkening under a desk or seat
};

// How the `scan` set surveys this world: stations reached by commanded moves.
struct ScanPlan {
  double step_deg = 20.0;
  int steps = 18;
  double yaw_noise_deg = 1.5;
  double missed_turn_probability = 0.06;
  double move_noise_fraction = 0.08;
  double move_yaw_noise_deg = 3.0;
  std::vector<Eigen::Vector2d> moves;  // (forward_m, yaw_deg) to reach stations 1, 2, ...
};

struct Scene {
  std::string name;
  std::string file;  // where it came from ("builtin:lab" for built-ins)
  std::vector<Material> materials;
  int floor_material = 0;
  SceneLighting lighting;
  ScanPlan scan;
  std::vector<SceneObject> objects;
  std::vector<Shape> shapes;
  std::vector<FloorPatch> floor_patches;  // rugs: drawn on the floor, never obstacles
  Eigen::Vector2d bounds_min = Eigen::Vector2d::Constant(-5.0);  // floor plan of the world
  Eigen::Vector2d bounds_max = Eigen::Vector2d::Constant(5.0);
  Json source;  // the scene JSON it was parsed from

  int FindMaterial(const std::string& name) const;  // -1 when absent
  int AddObject(const std::string& label, const std::string& type);
};

Scene SceneFromJson(const Json& json, const std::string& file);
Scene LoadScene(const std::string& path);

// Built-in worlds: "lab" (the second paper's Figure 6), "arena" (the first
// paper's cones and green tags), "range" (an empty room for calibration), and
// rooms of other kinds for the mapper (docs/synthetic_world.md).
std::vector<std::string> BuiltinWorldNames();
std::string BuiltinWorldJson(const std::string& name);  // "" when unknown
// A built-in name or a path to a scene JSON.
Scene LoadWorld(const std::string& name_or_path);

// The floor-plan truth of a scene: obstacles with footprints in the world frame
// (walls included), elevated parts with their height range, landmarks (cones,
// tags) and floor patches (rugs, which are floor). This is what a dataset's
// manifest holds as scene_truth.
Json SceneTruthJson(const Scene& scene);

// 2D polygon of a shape's footprint on the floor plan (counter-clockwise).
std::vector<Eigen::Vector2d> ShapeFootprint(const Shape& shape);
// Width and height of a chessboard panel: `cols` x `rows` inner corners
// ((cols + 1) x (rows + 1) squares) and a white margin of 0.6 squares.
Eigen::Vector2d ChessboardPanelSize(int cols, int rows, double square_m);
// That panel as a shape (material and object left to the caller): its corner at
// `origin`, its squares along the unit axes `axis_u` (columns) and `axis_v` (rows).
Shape ChessboardPanel(int cols, int rows, double square_m, const Eigen::Vector3d& origin,
                      const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v);

// Distance from a floor point to the nearest footprint of what stands on the
// floor (bottom below 0.2 m, panels excepted); negative inside one.
double FloorClearanceM(const Scene& scene, const Eigen::Vector2d& point);
// The rectangle of a floor patch (counter-clockwise).
std::vector<Eigen::Vector2d> FloorPatchPolygon(const FloorPatch& patch);

}  // namespace rovio
