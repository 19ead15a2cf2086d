#include "datasets/scene.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/camera_model.h"
#include "datasets/builtin_data.h"

namespace rovio {
namespace {

const std::set<std::string> kTextureKinds = {"plain",  "carpet", "wall",  "cardboard", "ribbed",   "wood",
                                             "fabric", "metal",  "tiles", "planks",    "chessboard"};
const std::set<std::string> kObjectTypes = {"room",  "wall", "box",  "cylinder", "cone",
                                            "chair", "desk", "panel", "rug"};

// sRGB in [0, 1] as written in scene files -> linear RGB used for shading.
float SrgbToLinear(double c) {
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

std::string FormatMetres(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

Eigen::Vector2d Point2(const JsonFields& f, const std::string& key) {
  const std::vector<double> p = f.Numbers(key, 2, -1000.0, 1000.0);
  return {p[0], p[1]};
}

Eigen::Vector3d Point3(const JsonFields& f, const std::string& key) {
  const std::vector<double> p = f.Numbers(key, 3, -1000.0, 1000.0);
  return {p[0], p[1], p[2]};
}

// A field that only one texture kind reads: given with another kind it is an error,
// like a misspelt field, rather than silently ignored.
double TextureFieldOr(const JsonFields& f, const Material& m, const std::string& key,
                      const std::set<std::string>& kinds, double fallback, double min, double max) {
  if (f.Has(key) && !kinds.count(m.texture)) {
    std::string names;
    for (const std::string& kind : kinds) names += (names.empty() ? "\"" : " or \"") + kind + "\"";
    f.Fail(key, "only read by texture " + names + " (this material's is \"" + m.texture + "\")");
  }
  return f.NumberOr(key, fallback, min, max);
}

// Joint and repeat sizes of the wall, tiles and planks textures.
void ParseTextureSizes(const JsonFields& f, Material& m) {
  m.baseboard_m = TextureFieldOr(f, m, "baseboard_m", {"wall"}, m.baseboard_m, 0.0, 1.0);
  m.tile_m = TextureFieldOr(f, m, "tile_m", {"tiles"}, m.tile_m, 0.02, 2.0);
  m.plank_m = TextureFieldOr(f, m, "plank_m", {"planks"}, m.plank_m, 0.02, 1.0);
  const double pitch = m.texture == "planks" ? m.plank_m : m.tile_m;
  m.grout_m = TextureFieldOr(f, m, "grout_m", {"tiles", "planks"}, m.texture == "planks" ? 0.0015 : 0.004, 0.0, 0.05);
  if (m.grout_m > pitch / 4.0) {
    f.Fail("grout_m", "joint of " + FormatMetres(m.grout_m) + " m is wider than a quarter of the " +
                          (m.texture == "planks" ? "plank (plank_m " : "tile (tile_m ") + FormatMetres(pitch) + " m)");
  }
}

Material MaterialFromJson(const std::string& name, const JsonFields& f) {
  f.RejectUnknownKeys({"texture", "colors", "texel_m", "emissive", "feature_density", "class", "baseboard_m",
                       "tile_m", "plank_m", "grout_m"});
  Material m;
  m.name = name;
  m.texture = f.ChoiceOr("texture", kTextureKinds, "plain");
  m.is_chessboard = m.texture == "chessboard";
  const Json& colors = f.Raw("colors");
  if (!colors.is_array() || colors.empty()) f.Fail("colors", "expected a non-empty array of [r, g, b]");
  for (size_t i = 0; i < colors.size(); ++i) {
    const std::string key = "colors[" + std::to_string(i) + "]";
    if (!colors[i].is_array() || colors[i].size() != 3) f.Fail(key, "expected [r, g, b] in 0..1");
    cv::Vec3f linear;
    for (int c = 0; c < 3; ++c) {
      if (!colors[i][c].is_number()) f.Fail(key, "expected [r, g, b] in 0..1");
      const double v = colors[i][c].get<double>();
      if (!std::isfinite(v) || v < 0.0 || v > 1.0) f.Fail(key, "components must be in 0..1");
      linear[c] = SrgbToLinear(v);
    }
    m.colors.push_back(linear);
  }
  m.texel_m = f.NumberOr("texel_m", m.texel_m, 1e-4, 0.1);
  m.emissive = f.NumberOr("emissive", 0.0, 0.0, 5.0);
  m.feature_density = f.NumberOr("feature_density", 1.0, 0.0, 10.0);
  m.mask_class = f.StringOr("class", "");
  ParseTextureSizes(f, m);
  return m;
}

class SceneBuilder {
 public:
  explicit SceneBuilder(Scene& scene) : scene_(scene) {}

  int Material(const JsonFields& f, const std::string& key, const std::string& fallback) {
    const std::string name = f.StringOr(key, fallback);
    const int index = scene_.FindMaterial(name);
    if (index < 0) f.Fail(key, "unknown material \"" + name + "\"");
    return index;
  }

  void AddBox(int object, int material, const Eigen::Vector2d& center, const Eigen::Vector3d& size,
              double yaw_rad, double z0) {
    Shape s;
    s.kind = ShapeKind::kBox;
    s.object = object;
    s.material = material;
    s.center = center;
    s.half_size = size.head<2>() / 2.0;
    s.yaw_rad = yaw_rad;
    s.z0 = z0;
    s.z1 = z0 + size.z();
    scene_.shapes.push_back(s);
  }

  void AddConic(int object, int material, const Eigen::Vector2d& center, double r_bottom,
                double r_top, double z0, double z1) {
    Shape s;
    s.kind = ShapeKind::kConic;
    s.object = object;
    s.material = material;
    s.center = center;
    s.radius_bottom = r_bottom;
    s.radius_top = r_top;
    s.z0 = z0;
    s.z1 = z1;
    scene_.shapes.push_back(s);
  }

  void AddWall(int object, int material, const Eigen::Vector2d& from, const Eigen::Vector2d& to,
               double thickness, double height) {
    const Eigen::Vector2d along = to - from;
    AddBox(object, material, (from + to) / 2.0, {along.norm(), thickness, height},
           std::atan2(along.y(), along.x()), 0.0);
  }

  void Room(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "x_m", "y_m", "height_m", "thickness_m", "material"});
    const std::vector<double> x = f.Numbers("x_m", 2, -1000.0, 1000.0);
    const std::vector<double> y = f.Numbers("y_m", 2, -1000.0, 1000.0);
    if (x[1] <= x[0]) f.Fail("x_m", "expected [min, max] with min < max");
    if (y[1] <= y[0]) f.Fail("y_m", "expected [min, max] with min < max");
    const double height = f.NumberOr("height_m", 2.4, 0.05, 20.0);
    const double t = f.NumberOr("thickness_m", 0.12, 0.01, 2.0);
    const int material = Material(f, "material", "wall_paint");
    const std::string label = f.StringOr("label", "wall");
    // Inner faces on the given bounds; each wall is its own object.
    const double h = t / 2.0;
    AddWall(scene_.AddObject(label, "room"), material, {x[0] - t, y[0] - h}, {x[1] + t, y[0] - h}, t, height);
    AddWall(scene_.AddObject(label, "room"), material, {x[1] + h, y[0] - t}, {x[1] + h, y[1] + t}, t, height);
    AddWall(scene_.AddObject(label, "room"), material, {x[1] + t, y[1] + h}, {x[0] - t, y[1] + h}, t, height);
    AddWall(scene_.AddObject(label, "room"), material, {x[0] - h, y[1] + t}, {x[0] - h, y[0] - t}, t, height);
  }

  void Wall(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "from", "to", "height_m", "thickness_m", "material"});
    const Eigen::Vector2d from = Point2(f, "from"), to = Point2(f, "to");
    if ((to - from).norm() < 1e-3) f.Fail("to", "wall has no length");
    AddWall(scene_.AddObject(f.StringOr("label", "wall"), "wall"), Material(f, "material", "wall_paint"),
            from, to, f.NumberOr("thickness_m", 0.12, 0.01, 2.0), f.NumberOr("height_m", 2.4, 0.05, 20.0));
  }

  void Box(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "center", "size_m", "yaw_deg", "z0_m", "material", "tags"});
    const std::vector<double> size = f.Numbers("size_m", 3, 1e-3, 100.0);
    const int object = scene_.AddObject(f.StringOr("label", "box"), "box");
    AddBox(object, Material(f, "material", "cardboard"), Point2(f, "center"), {size[0], size[1], size[2]},
           DegToRad(f.NumberOr("yaw_deg", 0.0, -360.0, 360.0)), f.NumberOr("z0_m", 0.0, 0.0, 100.0));
    Shape& box = scene_.shapes.back();
    if (!f.Has("tags")) return;
    for (const JsonFields& t : f.ObjectArray("tags")) {
      t.RejectUnknownKeys({"face", "u_m", "z_m", "width_m", "height_m", "material"});
      static const std::map<std::string, int> kFaces = {{"+x", 0}, {"-x", 1}, {"+y", 2}, {"-y", 3}};
      Decal d;
      d.face = kFaces.at(t.Choice("face", {"+x", "-x", "+y", "-y"}));
      d.u_m = t.NumberOr("u_m", 0.0, -100.0, 100.0);
      d.width_m = t.Number("width_m", 1e-3, 100.0);
      d.height_m = t.Number("height_m", 1e-3, 100.0);
      d.z_m = t.NumberOr("z_m", box.z0 + (box.z1 - box.z0) / 2.0, 0.0, 100.0);
      d.material = Material(t, "material", "tag_green");
      const double face_half = d.face < 2 ? box.half_size.y() : box.half_size.x();
      if (std::abs(d.u_m) + d.width_m / 2.0 > face_half + 1e-9) {
        t.Fail("width_m", "tag does not fit on its face: it spans u " + FormatMetres(d.u_m - d.width_m / 2.0) +
                              ".." + FormatMetres(d.u_m + d.width_m / 2.0) + " m, the face " +
                              FormatMetres(-face_half) + ".." + FormatMetres(face_half) + " m");
      }
      if (d.z_m - d.height_m / 2.0 < box.z0 - 1e-9 || d.z_m + d.height_m / 2.0 > box.z1 + 1e-9) {
        t.Fail("height_m", "tag does not fit on its face: it spans z " + FormatMetres(d.z_m - d.height_m / 2.0) +
                               ".." + FormatMetres(d.z_m + d.height_m / 2.0) + " m, the face " +
                               FormatMetres(box.z0) + ".." + FormatMetres(box.z1) + " m");
      }
      box.decals.push_back(d);
    }
  }

  void Cylinder(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "center", "radius_m", "height_m", "z0_m", "material"});
    const double r = f.Number("radius_m", 1e-3, 100.0);
    const double z0 = f.NumberOr("z0_m", 0.0, 0.0, 100.0);
    AddConic(scene_.AddObject(f.StringOr("label", "cylinder"), "cylinder"), Material(f, "material", "plastic"),
             Point2(f, "center"), r, r, z0, z0 + f.Number("height_m", 1e-3, 100.0));
  }

  void Cone(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "center", "base_radius_m", "top_radius_m", "height_m",
                         "base_size_m", "material"});
    const Eigen::Vector2d c = Point2(f, "center");
    const double r0 = f.NumberOr("base_radius_m", 0.09, 1e-3, 10.0);
    const double r1 = f.NumberOr("top_radius_m", 0.012, 0.0, r0);
    const double h = f.NumberOr("height_m", 0.3, 1e-2, 10.0);
    const double base = f.NumberOr("base_size_m", 2.3 * r0, 0.0, 20.0);
    if (base > 0.0 && base < 2.0 * r0) f.Fail("base_size_m", "base plate narrower than the cone");
    const int object = scene_.AddObject(f.StringOr("label", "cone"), "cone");
    const int material = Material(f, "material", "cone_orange");
    const double plate = base > 0.0 ? 0.015 : 0.0;
    if (base > 0.0) AddBox(object, material, c, {base, base, plate}, 0.0, 0.0);
    AddConic(object, material, c, r0, r1, plate, plate + h);
  }

  void Chair(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "center", "yaw_deg", "seat_size_m", "seat_height_m",
                         "leg_radius_m", "back_height_m", "material", "leg_material"});
    const Eigen::Vector2d c = Point2(f, "center");
    const double yaw = DegToRad(f.NumberOr("yaw_deg", 0.0, -360.0, 360.0));
    const std::vector<double> seat =
        f.Has("seat_size_m") ? f.Numbers("seat_size_m", 2, 0.1, 3.0) : std::vector<double>{0.44, 0.42};
    const double seat_h = f.NumberOr("seat_height_m", 0.45, 0.1, 2.0);
    const double leg_r = f.NumberOr("leg_radius_m", 0.012, 0.003, 0.2);
    const double back_h = f.NumberOr("back_height_m", 0.4, 0.0, 2.0);
    const int object = scene_.AddObject(f.StringOr("label", "chair"), "chair");
    const int material = Material(f, "material", "fabric_dark");
    const int leg_material = Material(f, "leg_material", "metal");
    const Eigen::Rotation2Dd R(yaw);
    const double thick = 0.035;
    // Chair frame: x forward (the way a sitter faces), back at -x.
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        const Eigen::Vector2d leg(sx * (seat[0] / 2 - 0.03), sy * (seat[1] / 2 - 0.03));
        AddConic(object, leg_material, c + R * leg, leg_r, leg_r, 0.0, seat_h - thick);
      }
    }
    AddBox(object, material, c, {seat[0], seat[1], thick}, yaw, seat_h - thick);
    if (back_h > 0.0) {
      AddBox(object, material, c + R * Eigen::Vector2d(-seat[0] / 2 + 0.015, 0.0), {0.03, seat[1], back_h},
             yaw, seat_h);
    }
  }

  void Desk(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "center", "yaw_deg", "size_m", "height_m", "top_thickness_m",
                         "leg_size_m", "material", "leg_material"});
    const Eigen::Vector2d c = Point2(f, "center");
    const double yaw = DegToRad(f.NumberOr("yaw_deg", 0.0, -360.0, 360.0));
    const std::vector<double> size = f.Numbers("size_m", 2, 0.1, 10.0);
    const double height = f.NumberOr("height_m", 0.74, 0.1, 3.0);
    const double top = f.NumberOr("top_thickness_m", 0.03, 0.005, 0.5);
    const double leg = f.NumberOr("leg_size_m", 0.045, 0.005, 0.5);
    if (top >= height) f.Fail("top_thickness_m", "desk top thicker than the desk is high");
    const int object = scene_.AddObject(f.StringOr("label", "desk"), "desk");
    const int material = Material(f, "material", "wood");
    const int leg_material = Material(f, "leg_material", "metal");
    const Eigen::Rotation2Dd R(yaw);
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        const Eigen::Vector2d p(sx * (size[0] / 2 - leg), sy * (size[1] / 2 - leg));
        AddBox(object, leg_material, c + R * p, {leg, leg, height - top}, yaw, 0.0);
      }
    }
    AddBox(object, material, c, {size[0], size[1], top}, yaw, height - top);
  }

  void Panel(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "origin", "axis_u", "axis_v", "width_m", "height_m", "material", "board"});
    Shape s;
    s.kind = ShapeKind::kPanel;
    s.object = scene_.AddObject(f.StringOr("label", "panel"), "panel");
    s.material = Material(f, "material", "wall_paint");
    s.origin = Point3(f, "origin");
    s.axis_u = Point3(f, "axis_u");
    s.axis_v = Point3(f, "axis_v");
    if (s.axis_u.norm() < 1e-9 || s.axis_v.norm() < 1e-9) f.Fail("axis_u", "axes must not be zero");
    s.axis_u.normalize();
    s.axis_v = (s.axis_v - s.axis_v.dot(s.axis_u) * s.axis_u);
    if (s.axis_v.norm() < 1e-6) f.Fail("axis_v", "axis_v is parallel to axis_u");
    s.axis_v.normalize();
    s.width_m = f.Number("width_m", 1e-3, 100.0);
    s.height_m = f.Number("height_m", 1e-3, 100.0);
    // A chessboard: (cols + 1) x (rows + 1) squares centred on the panel.
    if (auto board = f.OptionalObject("board")) {
      board->RejectUnknownKeys({"cols", "rows", "square_m"});
      s.board_cols = board->Integer("cols", 2, 100);
      s.board_rows = board->Integer("rows", 2, 100);
      s.square_m = board->Number("square_m", 1e-4, 1.0);
      if ((s.board_cols + 1) * s.square_m > s.width_m + 1e-9 || (s.board_rows + 1) * s.square_m > s.height_m + 1e-9) {
        f.Fail("board", "the squares do not fit on the panel");
      }
      if (!scene_.materials[s.material].is_chessboard) f.Fail("material", "a board needs a chessboard material");
    }
    scene_.shapes.push_back(s);
  }

  // A rug: a rectangle of floor in other materials. No shape: it stands in no
  // one's way, casts no shadow and is floor to the column truth.
  void Rug(const JsonFields& f) {
    f.RejectUnknownKeys({"type", "label", "center", "size_m", "yaw_deg", "material", "border_material", "border_m"});
    FloorPatch patch;
    patch.center = Point2(f, "center");
    const std::vector<double> size = f.Numbers("size_m", 2, 0.05, 100.0);
    patch.half_size = Eigen::Vector2d(size[0], size[1]) / 2.0;
    patch.yaw_rad = DegToRad(f.NumberOr("yaw_deg", 0.0, -360.0, 360.0));
    patch.material = Material(f, "material", "rug_red");
    if (f.Has("border_material")) {
      patch.border_material = Material(f, "border_material", "");
      patch.border_m = f.NumberOr("border_m", 0.08, 0.001, 50.0);
      if (patch.border_m >= patch.half_size.minCoeff()) {
        f.Fail("border_m", "border of " + FormatMetres(patch.border_m) + " m leaves no middle on a rug " +
                               FormatMetres(size[0]) + " x " + FormatMetres(size[1]) + " m");
      }
    } else if (f.Has("border_m")) {
      f.Fail("border_m", "a border needs a border_material");
    }
    patch.object = scene_.AddObject(f.StringOr("label", "rug"), "rug");
    scene_.floor_patches.push_back(patch);
  }

  void Object(const JsonFields& f) {
    const std::string type = f.Choice("type", kObjectTypes);
    if (type == "room") Room(f);
    else if (type == "wall") Wall(f);
    else if (type == "box") Box(f);
    else if (type == "cylinder") Cylinder(f);
    else if (type == "cone") Cone(f);
    else if (type == "chair") Chair(f);
    else if (type == "desk") Desk(f);
    else if (type == "rug") Rug(f);
    else Panel(f);
  }

 private:
  Scene& scene_;
};

void ParseLighting(const JsonFields& f, SceneLighting& l) {
  f.RejectUnknownKeys({"ambient", "diffuse", "direction", "exposure_jitter", "tint_jitter",
                       "direction_jitter_deg", "contact_shadow", "contact_radius_m", "under_shadow"});
  l.ambient = f.NumberOr("ambient", l.ambient, 0.0, 5.0);
  l.diffuse = f.NumberOr("diffuse", l.diffuse, 0.0, 5.0);
  if (f.Has("direction")) {
    l.direction = Point3(f, "direction");
    if (l.direction.z() >= 0.0) f.Fail("direction", "light must travel downwards (z < 0)");
    l.direction.normalize();
  }
  l.exposure_jitter = f.NumberOr("exposure_jitter", l.exposure_jitter, 0.0, 0.9);
  l.tint_jitter = f.NumberOr("tint_jitter", l.tint_jitter, 0.0, 0.5);
  l.direction_jitter_deg = f.NumberOr("direction_jitter_deg", l.direction_jitter_deg, 0.0, 60.0);
  l.contact_shadow = f.NumberOr("contact_shadow", l.contact_shadow, 0.0, 1.0);
  l.contact_radius_m = f.NumberOr("contact_radius_m", l.contact_radius_m, 1e-3, 1.0);
  l.under_shadow = f.NumberOr("under_shadow", l.under_shadow, 0.0, 1.0);
}

void ParseScanPlan(const JsonFields& f, ScanPlan& p) {
  f.RejectUnknownKeys({"step_deg", "steps", "yaw_noise_deg", "missed_turn_probability",
                       "move_noise_fraction", "move_yaw_noise_deg", "moves"});
  p.step_deg = f.NumberOr("step_deg", p.step_deg, 1.0, 180.0);
  p.steps = f.IntegerOr("steps", static_cast<int>(std::lround(360.0 / p.step_deg)), 1, 360);
  p.yaw_noise_deg = f.NumberOr("yaw_noise_deg", p.yaw_noise_deg, 0.0, 30.0);
  p.missed_turn_probability = f.NumberOr("missed_turn_probability", p.missed_turn_probability, 0.0, 1.0);
  p.move_noise_fraction = f.NumberOr("move_noise_fraction", p.move_noise_fraction, 0.0, 1.0);
  p.move_yaw_noise_deg = f.NumberOr("move_yaw_noise_deg", p.move_yaw_noise_deg, 0.0, 45.0);
  if (!f.Has("moves")) return;
  for (const JsonFields& m : f.ObjectArray("moves")) {
    m.RejectUnknownKeys({"forward_m", "yaw_deg"});
    p.moves.emplace_back(m.Number("forward_m", -20.0, 20.0), m.NumberOr("yaw_deg", 0.0, -360.0, 360.0));
  }
}

void ParseMaterials(const Json& json, const std::string& file, Scene& scene) {
  const JsonFields top(json, file, "materials");
  for (auto it = json.begin(); it != json.end(); ++it) {
    Material m = MaterialFromJson(it.key(), JsonFields(top.Raw(it.key()), file, top.PathOf(it.key())));
    const int existing = scene.FindMaterial(it.key());
    if (existing >= 0) scene.materials[existing] = m;
    else scene.materials.push_back(m);
  }
}

void ComputeBounds(Scene& scene) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = Eigen::Vector2d::Constant(-1e9);
  for (const Shape& s : scene.shapes) {
    for (const Eigen::Vector2d& p : ShapeFootprint(s)) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (scene.shapes.empty()) {
    lo = Eigen::Vector2d::Constant(-5.0);
    hi = Eigen::Vector2d::Constant(5.0);
  }
  scene.bounds_min = lo;
  scene.bounds_max = hi;
}

}  // namespace

int Scene::FindMaterial(const std::string& name) const {
  for (size_t i = 0; i < materials.size(); ++i) {
    if (materials[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int Scene::AddObject(const std::string& label, const std::string& type) {
  objects.push_back({label, type});
  return static_cast<int>(objects.size()) - 1;
}

Scene SceneFromJson(const Json& json, const std::string& file) {
  const JsonFields top(json, file);
  top.RejectUnknownKeys({"format", "version", "name", "materials", "floor", "lighting", "scan", "objects"});
  if (top.String("format") != "rovio-scene") {
    top.Fail("format", "expected \"rovio-scene\", found \"" + top.String("format") + "\"");
  }
  if (top.Integer("version") != 1) top.Fail("version", "unsupported version (this build reads 1)");

  Scene scene;
  scene.file = file;
  scene.source = json;
  scene.name = top.String("name");
  // Built-in materials first; the scene's own override or extend them.
  ParseMaterials(ParseJsonText(BuiltinMaterialsJson(), "builtin:materials"), "builtin:materials", scene);
  if (top.Has("materials")) {
    if (!top.Raw("materials").is_object()) top.Fail("materials", "expected an object of named materials");
    ParseMaterials(top.Raw("materials"), file, scene);
  }
  SceneBuilder builder(scene);
  const JsonFields floor = top.Object("floor");
  floor.RejectUnknownKeys({"material"});
  scene.floor_material = builder.Material(floor, "material", "carpet");
  if (auto lighting = top.OptionalObject("lighting")) ParseLighting(*lighting, scene.lighting);
  if (auto scan = top.OptionalObject("scan")) ParseScanPlan(*scan, scene.scan);
  for (const JsonFields& object : top.ObjectArray("objects")) builder.Object(object);
  ComputeBounds(scene);
  return scene;
}

Scene LoadScene(const std::string& path) { return SceneFromJson(ReadJsonFile(path), path); }

std::vector<std::string> BuiltinWorldNames() {
  std::vector<std::string> names;
  for (const BuiltinWorldFile& world : BuiltinWorldFiles()) names.push_back(world.name);
  return names;
}

std::string BuiltinWorldJson(const std::string& name) {
  for (const BuiltinWorldFile& world : BuiltinWorldFiles()) {
    if (name == world.name) return world.json;
  }
  return "";
}

Scene LoadWorld(const std::string& name_or_path) {
  const std::string text = BuiltinWorldJson(name_or_path);
  if (!text.empty()) {
    const std::string origin = "builtin:" + name_or_path;
    return SceneFromJson(ParseJsonText(text, origin), origin);
  }
  return LoadScene(name_or_path);
}

std::vector<Eigen::Vector2d> ShapeFootprint(const Shape& s) {
  std::vector<Eigen::Vector2d> polygon;
  switch (s.kind) {
    case ShapeKind::kBox: {
      const Eigen::Rotation2Dd R(s.yaw_rad);
      const Eigen::Vector2d h = s.half_size;
      for (const Eigen::Vector2d& corner : {Eigen::Vector2d(h.x(), h.y()), Eigen::Vector2d(-h.x(), h.y()),
                                            Eigen::Vector2d(-h.x(), -h.y()), Eigen::Vector2d(h.x(), -h.y())}) {
        polygon.push_back(s.center + R * corner);
      }
      break;
    }
    case ShapeKind::kConic: {
      const double r = std::max(s.radius_bottom, s.radius_top);
      constexpr int kSides = 32;
      for (int i = 0; i < kSides; ++i) {
        const double a = 2.0 * kPi * i / kSides;
        // Circumscribed polygon, so the truth footprint contains the circle.
        const double rc = r / std::cos(kPi / kSides);
        polygon.push_back(s.center + rc * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
      break;
    }
    case ShapeKind::kPanel: {
      for (const Eigen::Vector3d& p :
           {s.origin, Eigen::Vector3d(s.origin + s.width_m * s.axis_u),
            Eigen::Vector3d(s.origin + s.width_m * s.axis_u + s.height_m * s.axis_v),
            Eigen::Vector3d(s.origin + s.height_m * s.axis_v)}) {
        polygon.push_back(p.head<2>());
      }
      break;
    }
  }
  return polygon;
}

std::vector<Eigen::Vector2d> FloorPatchPolygon(const FloorPatch& patch) {
  const Eigen::Rotation2Dd R(patch.yaw_rad);
  const Eigen::Vector2d h = patch.half_size;
  std::vector<Eigen::Vector2d> polygon;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(h.x(), h.y()), Eigen::Vector2d(-h.x(), h.y()),
                                        Eigen::Vector2d(-h.x(), -h.y()), Eigen::Vector2d(h.x(), -h.y())}) {
    polygon.push_back(patch.center + R * corner);
  }
  return polygon;
}

namespace {

std::pair<double, double> ShapeZRange(const Shape& s) {
  if (s.kind != ShapeKind::kPanel) return {s.z0, s.z1};
  double lo = 1e9, hi = -1e9;
  for (const Eigen::Vector3d& p : {s.origin, Eigen::Vector3d(s.origin + s.width_m * s.axis_u),
                                   Eigen::Vector3d(s.origin + s.height_m * s.axis_v),
                                   Eigen::Vector3d(s.origin + s.width_m * s.axis_u + s.height_m * s.axis_v)}) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  return {lo, hi};
}

}  // namespace

Json SceneTruthJson(const Scene& scene) {
  Json obstacles = Json::array();
  Json landmarks = Json::array();
  for (size_t i = 0; i < scene.shapes.size(); ++i) {
    const Shape& s = scene.shapes[i];
    Json footprint = Json::array();
    for (const Eigen::Vector2d& p : ShapeFootprint(s)) footprint.push_back({p.x(), p.y()});
    const auto [z0, z1] = ShapeZRange(s);
    obstacles.push_back({{"label", scene.objects[s.object].label},
                         {"object", s.object},
                         {"footprint", footprint},
                         {"z_range_m", {z0, z1}},
                         {"touches_floor", z0 <= 1e-9}});
    for (const Decal& d : s.decals) {
      // Tag centre in the world: on the face, offset along it.
      const Eigen::Rotation2Dd R(s.yaw_rad);
      const Eigen::Vector2d normal = d.face == 0 ? Eigen::Vector2d(1, 0)
                                     : d.face == 1 ? Eigen::Vector2d(-1, 0)
                                     : d.face == 2 ? Eigen::Vector2d(0, 1)
                                                   : Eigen::Vector2d(0, -1);
      const Eigen::Vector2d along(-normal.y(), normal.x());
      const Eigen::Vector2d half = s.half_size;
      const Eigen::Vector2d local = normal.cwiseProduct(half) + d.u_m * along;
      const Eigen::Vector2d p = s.center + R * local;
      const Eigen::Vector2d n = R * normal;
      landmarks.push_back({{"label", scene.materials[d.material].mask_class.empty()
                                         ? std::string("tag")
                                         : scene.materials[d.material].mask_class},
                           {"object", s.object},
                           {"x_m", p.x()},
                           {"y_m", p.y()},
                           {"z_m", d.z_m},
                           {"normal", {n.x(), n.y()}},
                           {"width_m", d.width_m},
                           {"height_m", d.height_m}});
    }
  }
  // Cones are landmarks too: one per cone object, at its axis.
  for (size_t i = 0; i < scene.shapes.size(); ++i) {
    const Shape& s = scene.shapes[i];
    if (s.kind == ShapeKind::kConic && scene.objects[s.object].type == "cone") {
      landmarks.push_back({{"label", scene.objects[s.object].label},
                           {"object", s.object},
                           {"x_m", s.center.x()},
                           {"y_m", s.center.y()},
                           {"z_m", 0.0},
                           {"radius_m", s.radius_bottom}});
    }
  }
  // Rugs are floor: listed apart, so that nothing takes them for obstacles.
  Json floor_patches = Json::array();
  for (const FloorPatch& patch : scene.floor_patches) {
    Json polygon = Json::array();
    for (const Eigen::Vector2d& p : FloorPatchPolygon(patch)) polygon.push_back({p.x(), p.y()});
    floor_patches.push_back({{"label", scene.objects[patch.object].label},
                             {"object", patch.object},
                             {"polygon", polygon},
                             {"material", scene.materials[patch.material].name},
                             {"border_m", patch.border_material >= 0 ? patch.border_m : 0.0}});
  }
  return {{"obstacles", obstacles}, {"landmarks", landmarks}, {"floor_patches", floor_patches}};
}

double FloorClearanceM(const Scene& scene, const Eigen::Vector2d& p) {
  double best = 1e9;
  for (const Shape& s : scene.shapes) {
    if (s.kind == ShapeKind::kPanel || s.z0 > 0.2) continue;
    std::vector<cv::Point2f> polygon;
    for (const Eigen::Vector2d& q : ShapeFootprint(s)) polygon.emplace_back(float(q.x()), float(q.y()));
    const double d = cv::pointPolygonTest(polygon, cv::Point2f(float(p.x()), float(p.y())), true);
    best = std::min(best, -d);  // pointPolygonTest is positive inside: clearance is negative there
  }
  return best;
}

Eigen::Vector2d ChessboardPanelSize(int cols, int rows, double square_m) {
  const double margin = 0.6 * square_m;
  return {(cols + 1) * square_m + 2 * margin, (rows + 1) * square_m + 2 * margin};
}

Shape ChessboardPanel(int cols, int rows, double square_m, const Eigen::Vector3d& origin,
                      const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v) {
  const Eigen::Vector2d size = ChessboardPanelSize(cols, rows, square_m);
  Shape panel;
  panel.kind = ShapeKind::kPanel;
  panel.origin = origin;
  panel.axis_u = axis_u;
  panel.axis_v = axis_v;
  panel.width_m = size.x();
  panel.height_m = size.y();
  panel.board_cols = cols;
  panel.board_rows = rows;
  panel.square_m = square_m;
  return panel;
}

}  // namespace rovio
