// Scene descriptions ("rovio-scene", version 1, docs/scene.md): parsing,
// expansion of composite objects into shapes, scene truth, and bad input.
// Every expected number below is worked out by hand from the object's
// parameters, not taken from the parser.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "datasets/scene.h"

namespace rovio {
namespace {

constexpr double kTol = 1e-9;

// A minimal valid scene around `objects` (and optional own materials).
Json SceneJson(const Json& objects, const Json& materials = nullptr) {
  Json json = {{"format", "rovio-scene"},
               {"version", 1},
               {"name", "test"},
               {"floor", {{"material", "carpet"}}},
               {"objects", objects}};
  if (!materials.is_null()) json["materials"] = materials;
  return json;
}

const Json kRoom = {{"type", "room"}, {"x_m", {0.0, 4.0}}, {"y_m", {-1.0, 1.0}}};

struct Extent {
  double x0, x1, y0, y1;
};

Extent FootprintExtent(const Shape& shape) {
  Extent e{1e9, -1e9, 1e9, -1e9};
  for (const Eigen::Vector2d& p : ShapeFootprint(shape)) {
    e.x0 = std::min(e.x0, p.x());
    e.x1 = std::max(e.x1, p.x());
    e.y0 = std::min(e.y0, p.y());
    e.y1 = std::max(e.y1, p.y());
  }
  return e;
}

Eigen::Vector2d FootprintCentroid(const Shape& shape) {
  const std::vector<Eigen::Vector2d> polygon = ShapeFootprint(shape);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : polygon) sum += p;
  return sum / static_cast<double>(polygon.size());
}

double SignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double area = 0.0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    area += a.x() * b.y() - a.y() * b.x();
  }
  return area / 2.0;
}

// The shapes of object `object`, in order.
std::vector<Shape> ShapesOf(const Scene& scene, int object) {
  std::vector<Shape> shapes;
  for (const Shape& s : scene.shapes) {
    if (s.object == object) shapes.push_back(s);
  }
  return shapes;
}

// The obstacles of scene truth that belong to object `object`, in order.
std::vector<Json> TruthObstaclesOf(const Json& truth, int object) {
  std::vector<Json> out;
  for (const Json& o : truth["obstacles"]) {
    if (o["object"].get<int>() == object) out.push_back(o);
  }
  return out;
}

// The InputError message SceneFromJson gives for `json`; fails the test when none.
std::string ErrorOf(const Json& json) {
  try {
    SceneFromJson(json, "test.scene.json");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << json.dump();
  return "";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// --- Built-in worlds --------------------------------------------------------------------------

TEST(BuiltinWorlds, EachParses) {
  const std::vector<std::string> names = BuiltinWorldNames();
  EXPECT_EQ(names, (std::vector<std::string>{"lab", "arena", "range", "baseboard-dark", "baseboard-light",
                                              "bare-walls", "hardwood", "tiles", "rug", "dim", "bright", "legs",
                                              "clutter", "distractors"}));
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Scene scene = LoadWorld(name);
    EXPECT_EQ(scene.name, name);
    EXPECT_EQ(scene.file, "builtin:" + name);
    EXPECT_FALSE(scene.shapes.empty());
    EXPECT_GE(scene.FindMaterial("chessboard"), 0);  // the built-in library is merged in
    const Json truth = SceneTruthJson(scene);
    EXPECT_EQ(truth["obstacles"].size(), scene.shapes.size());
    EXPECT_EQ(truth["floor_patches"].size(), scene.floor_patches.size());
    for (const Shape& s : scene.shapes) {
      ASSERT_GE(s.object, 0);
      ASSERT_LT(s.object, static_cast<int>(scene.objects.size()));
      ASSERT_GE(s.material, 0);
      ASSERT_LT(s.material, static_cast<int>(scene.materials.size()));
    }
  }
}

TEST(BuiltinWorlds, MatchTheirSourceFiles) {
  const char* source = std::getenv("ROVIO_SOURCE_DIR");
  if (!source) GTEST_SKIP() << "ROVIO_SOURCE_DIR not set";
  for (const std::string& name : BuiltinWorldNames()) {
    SCOPED_TRACE(name);
    const std::string path = std::string(source) + "/datasets/worlds/" + name + ".json";
    const Scene from_file = LoadWorld(path);
    const Scene builtin = LoadWorld(name);
    EXPECT_EQ(from_file.file, path);
    EXPECT_EQ(from_file.shapes.size(), builtin.shapes.size());
    EXPECT_EQ(SceneTruthJson(from_file), SceneTruthJson(builtin));
  }
}

TEST(SceneDocs, ExampleParses) {
  const char* source = std::getenv("ROVIO_SOURCE_DIR");
  if (!source) GTEST_SKIP() << "ROVIO_SOURCE_DIR not set";
  std::ifstream in(std::string(source) + "/docs/scene.md");
  ASSERT_TRUE(in) << "docs/scene.md";
  std::ostringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  // The last ```json block of docs/scene.md is its complete example.
  const size_t start = doc.rfind("```json\n");
  ASSERT_NE(start, std::string::npos);
  const size_t end = doc.find("```", start + 8);
  ASSERT_NE(end, std::string::npos);
  const Scene scene = SceneFromJson(ParseJsonText(doc.substr(start + 8, end - start - 8), "docs/scene.md"),
                                    "docs/scene.md");
  EXPECT_EQ(scene.name, "corner");
  EXPECT_EQ(scene.scan.steps, 12);
  EXPECT_EQ(scene.scan.moves.size(), 1u);
  const Json truth = SceneTruthJson(scene);
  EXPECT_EQ(truth["landmarks"].size(), 3u);  // two tags and a cone
}

TEST(BuiltinWorlds, WhatTheyHold) {
  // range: an empty room (4 walls) of x -1.5..7, y -3..3.
  const Scene range = LoadWorld("range");
  EXPECT_EQ(range.shapes.size(), 4u);
  EXPECT_TRUE(SceneTruthJson(range)["landmarks"].empty());
  EXPECT_NEAR(range.bounds_min.x(), -1.5 - 0.12, kTol);
  EXPECT_NEAR(range.bounds_max.y(), 3.0 + 0.12, kTol);

  // arena: 5 cones and 5 green tags on 3 boxes.
  const Json arena = SceneTruthJson(LoadWorld("arena"));
  int cones = 0, tags = 0;
  for (const Json& l : arena["landmarks"]) {
    if (l["label"] == "cone") ++cones;
    if (l["label"] == "tag") ++tags;
  }
  EXPECT_EQ(cones, 5);
  EXPECT_EQ(tags, 5);

  // lab: no cones or tags; a raised desk top and chair seat.
  const Scene lab = LoadWorld("lab");
  const Json truth = SceneTruthJson(lab);
  EXPECT_TRUE(truth["landmarks"].empty());
  int raised = 0;
  for (const Json& o : truth["obstacles"]) raised += o["touches_floor"].get<bool>() ? 0 : 1;
  EXPECT_EQ(raised, 3);  // desk top, chair seat, chair back
}

// Distance from p to a convex counter-clockwise polygon, negative inside.
double SignedDistanceToPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  double nearest = 1e9;
  bool inside = true;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    nearest = std::min(nearest, (a + t * ab - p).norm());
    inside = inside && ab.x() * (p - a).y() - ab.y() * (p - a).x() >= 0.0;
  }
  return inside ? -nearest : nearest;
}

// Clearance of a floor point from everything the robot would run into: shapes
// whose bottom is below 0.2 m (docs/synthetic_world.md, the scan set).
double Clearance(const Scene& scene, const Eigen::Vector2d& p) {
  double best = 1e9;
  for (const Shape& s : scene.shapes) {
    if (s.kind != ShapeKind::kPanel && s.z0 < 0.2) best = std::min(best, SignedDistanceToPolygon(p, ShapeFootprint(s)));
  }
  return best;
}

// The commanded (noise-free) stations of the scan: each station's scan turns
// `steps` times `step_deg`, the closing turn included, then the move turns and drives.
struct Station {
  Eigen::Vector2d position;
  double heading_deg;
};

std::vector<Station> CommandedStations(const Scene& scene) {
  std::vector<Station> stations = {{Eigen::Vector2d::Zero(), 0.0}};
  for (const Eigen::Vector2d& move : scene.scan.moves) {
    const Station& last = stations.back();
    const double heading = last.heading_deg + scene.scan.steps * scene.scan.step_deg + move.y();
    const double a = heading * 3.14159265358979323846 / 180.0;
    stations.push_back({last.position + move.x() * Eigen::Vector2d(std::cos(a), std::sin(a)), heading});
  }
  return stations;
}

// The mapper's rooms; "distractors" is, like "arena", a world for the colours set.
bool IsNewRoom(const std::string& name) {
  return name != "lab" && name != "arena" && name != "range" && name != "distractors";
}

TEST(BuiltinWorlds, ScanMovesKeepClearOfObstacles) {
  for (const std::string& name : BuiltinWorldNames()) {
    SCOPED_TRACE(name);
    const Scene scene = LoadWorld(name);
    const std::vector<Station> stations = CommandedStations(scene);
    if (IsNewRoom(name)) {
      EXPECT_GE(stations.size(), 3u) << "two or three stations";
      EXPECT_LE(stations.size(), 3u);
    }
    EXPECT_GE(Clearance(scene, stations[0].position), 0.15);
    for (size_t k = 1; k < stations.size(); ++k) {
      // The whole straight drive, not only where it ends.
      for (int i = 0; i <= 50; ++i) {
        const Eigen::Vector2d p = stations[k - 1].position + (stations[k].position - stations[k - 1].position) * (i / 50.0);
        ASSERT_GE(Clearance(scene, p), 0.15) << "move " << k - 1 << " at " << p.transpose();
      }
    }
  }
}

TEST(BuiltinWorlds, NewRoomMovesSurviveLostTurnsAndDistanceNoise) {
  // A lost turn leaves the robot short by step_deg when it starts the move;
  // rovio synth redraws only the move's own noise, so the new rooms leave room
  // for up to two lost turns and a 15 % longer or shorter drive.
  for (const std::string& name : BuiltinWorldNames()) {
    if (!IsNewRoom(name)) continue;
    SCOPED_TRACE(name);
    const Scene scene = LoadWorld(name);
    const std::vector<Station> stations = CommandedStations(scene);
    for (size_t k = 1; k < stations.size(); ++k) {
      for (int lost = 0; lost <= 2; ++lost) {
        for (double factor : {0.85, 1.0, 1.15}) {
          const double a = (stations[k].heading_deg - lost * scene.scan.step_deg) * 3.14159265358979323846 / 180.0;
          const Eigen::Vector2d end =
              stations[k - 1].position + factor * scene.scan.moves[k - 1].x() * Eigen::Vector2d(std::cos(a), std::sin(a));
          EXPECT_GE(Clearance(scene, end), 0.15) << "move " << k - 1 << ", " << lost << " lost turns, x" << factor;
        }
      }
    }
  }
}

TEST(BuiltinWorlds, NewRoomObjectsAreWithinReachOfTheStations) {
  // Every object standing on the floor is 0.3..2 m from the nearest station:
  // near enough to be ranged, not so near that it fills the view.
  for (const std::string& name : BuiltinWorldNames()) {
    if (!IsNewRoom(name)) continue;
    SCOPED_TRACE(name);
    const Scene scene = LoadWorld(name);
    const std::vector<Station> stations = CommandedStations(scene);
    std::vector<double> nearest(scene.objects.size(), 1e9);
    for (const Shape& s : scene.shapes) {
      if (s.z0 >= 0.2) continue;
      for (const Station& station : stations) {
        nearest[s.object] = std::min(nearest[s.object], SignedDistanceToPolygon(station.position, ShapeFootprint(s)));
      }
    }
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      if (scene.objects[i].type == "room" || nearest[i] >= 1e9) continue;  // walls, rugs
      EXPECT_GE(nearest[i], 0.3) << "object " << i << " (" << scene.objects[i].label << ")";
      EXPECT_LE(nearest[i], 2.0) << "object " << i << " (" << scene.objects[i].label << ")";
    }
  }
}

double Luminance(const cv::Vec3f& linear) { return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]; }

double MeanLuminance(const Material& m) {
  double sum = 0.0;
  for (const cv::Vec3f& c : m.colors) sum += Luminance(c);
  return sum / static_cast<double>(m.colors.size());
}

const Material& RoomWallMaterial(const Scene& scene) {
  for (const Shape& s : scene.shapes) {
    if (scene.objects[s.object].type == "room") return scene.materials[s.material];
  }
  throw std::runtime_error("no room");
}

TEST(BuiltinWorlds, EachNewRoomIsTheKindItsNameSays) {
  // Linear luminance: sRGB 0.2 is 0.033, sRGB 0.6 is 0.32.
  const Scene dark = LoadWorld("baseboard-dark");
  EXPECT_GT(RoomWallMaterial(dark).baseboard_m, 0.0);
  EXPECT_LT(Luminance(RoomWallMaterial(dark).colors[1]), 0.02);
  EXPECT_LT(MeanLuminance(dark.materials[dark.floor_material]), 0.033);

  const Scene light = LoadWorld("baseboard-light");
  EXPECT_GT(RoomWallMaterial(light).baseboard_m, 0.0);
  EXPECT_LT(Luminance(RoomWallMaterial(light).colors[1]), 0.02);
  EXPECT_GT(MeanLuminance(light.materials[light.floor_material]), 0.32);

  const Scene bare = LoadWorld("bare-walls");
  EXPECT_EQ(RoomWallMaterial(bare).texture, "wall");
  EXPECT_EQ(RoomWallMaterial(bare).baseboard_m, 0.0);

  const Scene hardwood = LoadWorld("hardwood");
  EXPECT_EQ(hardwood.materials[hardwood.floor_material].texture, "planks");
  const Scene tiles = LoadWorld("tiles");
  EXPECT_EQ(tiles.materials[tiles.floor_material].texture, "tiles");
  EXPECT_GT(tiles.materials[tiles.floor_material].grout_m, 0.0);

  const Scene rug = LoadWorld("rug");
  ASSERT_EQ(rug.floor_patches.size(), 1u);
  EXPECT_GE(rug.floor_patches[0].border_material, 0);
  EXPECT_GT(rug.floor_patches[0].border_m, 0.0);
  EXPECT_EQ(rug.materials[rug.floor_material].texture, "carpet");  // a rug lying on carpet

  const SceneLighting dim = LoadWorld("dim").lighting;
  EXPECT_LE(dim.ambient + dim.diffuse, 0.3);  // the default light is 1.0
  const SceneLighting bright = LoadWorld("bright").lighting;
  EXPECT_GE(bright.ambient + bright.diffuse, 1.5);
  EXPECT_GE(bright.diffuse, 3.0 * bright.ambient);
  EXPECT_GE(bright.direction.head<2>().norm(), std::abs(bright.direction.z()));  // a low sun: at most 45 deg high

  // legs: at least five chairs, stools and desks standing on legs no thicker than 3 cm.
  const Scene legs = LoadWorld("legs");
  int thin = 0;
  for (size_t i = 0; i < legs.objects.size(); ++i) {
    if (legs.objects[i].type != "chair" && legs.objects[i].type != "desk") continue;
    bool all_thin = true;
    for (const Shape& s : ShapesOf(legs, static_cast<int>(i))) {
      if (s.z0 > 0.0) continue;
      const double width = s.kind == ShapeKind::kConic ? 2.0 * s.radius_bottom : 2.0 * s.half_size.maxCoeff();
      all_thin = all_thin && width <= 0.03;
    }
    thin += all_thin;
  }
  EXPECT_GE(thin, 5);

  // clutter: at least eight small things (under 0.45 m across) within 0.1 m of a wall.
  const Scene clutter = LoadWorld("clutter");
  const Eigen::Vector2d lo(-1.2, -1.5), hi(2.9, 1.7);  // its room's inner bounds
  int near_walls = 0;
  for (size_t i = 0; i < clutter.objects.size(); ++i) {
    if (clutter.objects[i].type == "room") continue;
    double gap = 1e9, extent = 0.0;
    for (const Shape& s : ShapesOf(clutter, static_cast<int>(i))) {
      const Extent e = FootprintExtent(s);
      gap = std::min({gap, e.x0 - lo.x(), hi.x() - e.x1, e.y0 - lo.y(), hi.y() - e.y1});
      extent = std::max({extent, e.x1 - e.x0, e.y1 - e.y0});
    }
    near_walls += gap <= 0.1 && extent < 0.45;
  }
  EXPECT_GE(near_walls, 8);
}

// --- Geometry of the object types -------------------------------------------------------------

TEST(SceneGeometry, RoomWallsHaveInnerFacesOnTheBounds) {
  const Scene scene = SceneFromJson(SceneJson(Json::array({kRoom})), "room.json");
  ASSERT_EQ(scene.shapes.size(), 4u);
  ASSERT_EQ(scene.objects.size(), 4u);  // each wall its own object
  // Default thickness 0.12 m: each wall lies outside the room, its inner face on the bound,
  // and reaches 0.12 m past the corners. Walls in order: y = min, x = max, y = max, x = min.
  const std::vector<Extent> expected = {{-0.12, 4.12, -1.12, -1.00},
                                        {4.00, 4.12, -1.12, 1.12},
                                        {-0.12, 4.12, 1.00, 1.12},
                                        {-0.12, 0.00, -1.12, 1.12}};
  for (size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE("wall " + std::to_string(i));
    const Shape& s = scene.shapes[i];
    EXPECT_EQ(s.kind, ShapeKind::kBox);
    EXPECT_EQ(s.object, static_cast<int>(i));
    EXPECT_EQ(scene.objects[i].label, "wall");
    EXPECT_EQ(scene.objects[i].type, "room");
    EXPECT_EQ(scene.materials[s.material].name, "wall_paint");
    EXPECT_NEAR(s.z0, 0.0, kTol);
    EXPECT_NEAR(s.z1, 2.4, kTol);
    const Extent e = FootprintExtent(s);
    EXPECT_NEAR(e.x0, expected[i].x0, kTol);
    EXPECT_NEAR(e.x1, expected[i].x1, kTol);
    EXPECT_NEAR(e.y0, expected[i].y0, kTol);
    EXPECT_NEAR(e.y1, expected[i].y1, kTol);
    EXPECT_GT(SignedArea(ShapeFootprint(s)), 0.0);  // counter-clockwise
  }
  // No wall reaches into the room.
  for (const Shape& s : scene.shapes) {
    for (const Eigen::Vector2d& p : ShapeFootprint(s)) {
      const bool inside = p.x() > 1e-9 && p.x() < 4.0 - 1e-9 && p.y() > -1.0 + 1e-9 && p.y() < 1.0 - 1e-9;
      EXPECT_FALSE(inside) << p.transpose();
    }
  }
  EXPECT_NEAR(scene.bounds_min.x(), -0.12, kTol);
  EXPECT_NEAR(scene.bounds_min.y(), -1.12, kTol);
  EXPECT_NEAR(scene.bounds_max.x(), 4.12, kTol);
  EXPECT_NEAR(scene.bounds_max.y(), 1.12, kTol);
}

TEST(SceneGeometry, RoomThicknessAndHeight) {
  Json room = kRoom;
  room["thickness_m"] = 0.2;
  room["height_m"] = 1.0;
  const Scene scene = SceneFromJson(SceneJson(Json::array({room})), "room.json");
  ASSERT_EQ(scene.shapes.size(), 4u);
  const Extent e = FootprintExtent(scene.shapes[1]);  // the x = max wall
  EXPECT_NEAR(e.x0, 4.0, kTol);
  EXPECT_NEAR(e.x1, 4.2, kTol);
  EXPECT_NEAR(e.y0, -1.2, kTol);
  EXPECT_NEAR(e.y1, 1.2, kTol);
  EXPECT_NEAR(scene.shapes[1].z1, 1.0, kTol);
}

TEST(SceneGeometry, WallFromTo) {
  const Json wall = {{"type", "wall"}, {"from", {1.0, 1.0}}, {"to", {1.0, 3.0}}, {"thickness_m", 0.1}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({wall})), "wall.json");
  ASSERT_EQ(scene.shapes.size(), 1u);
  // Centred on the segment: x 0.95..1.05, y 1..3.
  const Extent e = FootprintExtent(scene.shapes[0]);
  EXPECT_NEAR(e.x0, 0.95, kTol);
  EXPECT_NEAR(e.x1, 1.05, kTol);
  EXPECT_NEAR(e.y0, 1.0, kTol);
  EXPECT_NEAR(e.y1, 3.0, kTol);
}

TEST(SceneGeometry, BoxYaw90Footprint) {
  const Json box = {{"type", "box"}, {"center", {1.0, 0.5}}, {"size_m", {0.4, 0.2, 0.3}}, {"yaw_deg", 90}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({box})), "box.json");
  ASSERT_EQ(scene.shapes.size(), 1u);
  const Shape& s = scene.shapes[0];
  EXPECT_EQ(scene.materials[s.material].name, "cardboard");  // the default
  EXPECT_EQ(scene.objects[0].label, "box");
  // Turned 90 deg counter-clockwise, the 0.4 m side lies along world y:
  // corners (+x,+y), (-x,+y), (-x,-y), (+x,-y) of the box frame map to
  // (1 - 0.1, 0.5 + 0.2), (0.9, 0.3), (1.1, 0.3), (1.1, 0.7).
  const std::vector<Eigen::Vector2d> expected = {{0.9, 0.7}, {0.9, 0.3}, {1.1, 0.3}, {1.1, 0.7}};
  const std::vector<Eigen::Vector2d> footprint = ShapeFootprint(s);
  ASSERT_EQ(footprint.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(footprint[i].x(), expected[i].x(), kTol) << "corner " << i;
    EXPECT_NEAR(footprint[i].y(), expected[i].y(), kTol) << "corner " << i;
  }
  EXPECT_NEAR(SignedArea(footprint), 0.08, kTol);
  const Json truth = SceneTruthJson(scene)["obstacles"][0];
  EXPECT_EQ(truth["footprint"].size(), 4u);
  EXPECT_NEAR(truth["footprint"][0][0].get<double>(), 0.9, kTol);
  EXPECT_NEAR(truth["footprint"][0][1].get<double>(), 0.7, kTol);
  EXPECT_NEAR(truth["z_range_m"][0].get<double>(), 0.0, kTol);
  EXPECT_NEAR(truth["z_range_m"][1].get<double>(), 0.3, kTol);
  EXPECT_TRUE(truth["touches_floor"].get<bool>());
}

TEST(SceneGeometry, RaisedBox) {
  const Json box = {{"type", "box"}, {"center", {0, 0}}, {"size_m", {0.2, 0.2, 0.1}}, {"z0_m", 0.5}};
  const Json truth = SceneTruthJson(SceneFromJson(SceneJson(Json::array({box})), "b.json"));
  EXPECT_NEAR(truth["obstacles"][0]["z_range_m"][0].get<double>(), 0.5, kTol);
  EXPECT_NEAR(truth["obstacles"][0]["z_range_m"][1].get<double>(), 0.6, kTol);
  EXPECT_FALSE(truth["obstacles"][0]["touches_floor"].get<bool>());
}

TEST(SceneGeometry, TagsAreLandmarksOnTheirFaces) {
  // The box of BoxYaw90Footprint: its +x face looks along world +y (at y = 0.7),
  // its -y face along world +x (at x = 1.1).
  const Json box = {{"type", "box"},
                    {"center", {1.0, 0.5}},
                    {"size_m", {0.4, 0.2, 0.3}},
                    {"yaw_deg", 90},
                    {"tags",
                     {{{"face", "+x"}, {"u_m", 0.03}, {"width_m", 0.1}, {"height_m", 0.1}, {"z_m", 0.15}},
                      {{"face", "-y"}, {"u_m", -0.1}, {"width_m", 0.1}, {"height_m", 0.06}}}}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({box})), "tags.json");
  ASSERT_EQ(scene.shapes.size(), 1u);
  ASSERT_EQ(scene.shapes[0].decals.size(), 2u);
  const Json landmarks = SceneTruthJson(scene)["landmarks"];
  ASSERT_EQ(landmarks.size(), 2u);

  // +x face: box-frame centre (0.2, 0) + 0.03 along the face (box +y) = (0.2, 0.03);
  // turned 90 deg: (-0.03, 0.2); in the world (0.97, 0.7). Normal world +y.
  const Json& a = landmarks[0];
  EXPECT_EQ(a["label"], "tag");  // tag_green's class
  EXPECT_EQ(a["object"], 0);
  EXPECT_NEAR(a["x_m"].get<double>(), 0.97, kTol);
  EXPECT_NEAR(a["y_m"].get<double>(), 0.7, kTol);
  EXPECT_NEAR(a["z_m"].get<double>(), 0.15, kTol);
  EXPECT_NEAR(a["normal"][0].get<double>(), 0.0, kTol);
  EXPECT_NEAR(a["normal"][1].get<double>(), 1.0, kTol);
  EXPECT_NEAR(a["width_m"].get<double>(), 0.1, kTol);
  EXPECT_NEAR(a["height_m"].get<double>(), 0.1, kTol);

  // -y face: box-frame centre (0, -0.1); along the face is box +x, so u = -0.1
  // gives (-0.1, -0.1); turned 90 deg: (0.1, -0.1); in the world (1.1, 0.4).
  // Normal: box -y turned 90 deg = world +x. z defaults to the middle of the box.
  const Json& b = landmarks[1];
  EXPECT_NEAR(b["x_m"].get<double>(), 1.1, kTol);
  EXPECT_NEAR(b["y_m"].get<double>(), 0.4, kTol);
  EXPECT_NEAR(b["z_m"].get<double>(), 0.15, kTol);
  EXPECT_NEAR(b["normal"][0].get<double>(), 1.0, kTol);
  EXPECT_NEAR(b["normal"][1].get<double>(), 0.0, kTol);
  EXPECT_EQ(scene.materials[scene.shapes[0].decals[1].material].name, "tag_green");
}

TEST(SceneGeometry, TagLabelIsTheMaterialClass) {
  const Json materials = {{"sticker", {{"colors", {{1.0, 0.0, 1.0}}}, {"class", "sticker"}}},
                          {"plain_paper", {{"colors", {{1.0, 1.0, 1.0}}}}}};
  const Json box = {{"type", "box"},
                    {"center", {0, 0}},
                    {"size_m", {0.4, 0.4, 0.4}},
                    {"tags",
                     {{{"face", "+y"}, {"width_m", 0.1}, {"height_m", 0.1}, {"material", "sticker"}},
                      {{"face", "-x"}, {"width_m", 0.1}, {"height_m", 0.1}, {"material", "plain_paper"}}}}};
  const Json landmarks = SceneTruthJson(SceneFromJson(SceneJson(Json::array({box}), materials), "t.json"))["landmarks"];
  ASSERT_EQ(landmarks.size(), 2u);
  EXPECT_EQ(landmarks[0]["label"], "sticker");
  EXPECT_EQ(landmarks[1]["label"], "tag");  // no class: "tag"
  // +y face of an unturned box at the origin: (0, 0.2); -x face: (-0.2, 0).
  EXPECT_NEAR(landmarks[0]["y_m"].get<double>(), 0.2, kTol);
  EXPECT_NEAR(landmarks[1]["x_m"].get<double>(), -0.2, kTol);
}

TEST(SceneGeometry, ConeIsALandmarkAtItsCentre) {
  const Json cone = {{"type", "cone"}, {"center", {2.0, -0.5}}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({cone})), "cone.json");
  // Defaults: base radius 0.09, top 0.012, height 0.3, a square base plate of
  // 2.3 * 0.09 = 0.207 m, 0.015 m thick, under the cone.
  ASSERT_EQ(scene.shapes.size(), 2u);
  ASSERT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(scene.objects[0].type, "cone");
  const Shape& plate = scene.shapes[0];
  const Shape& body = scene.shapes[1];
  EXPECT_EQ(plate.kind, ShapeKind::kBox);
  EXPECT_NEAR(plate.half_size.x(), 0.1035, kTol);
  EXPECT_NEAR(plate.z1, 0.015, kTol);
  EXPECT_EQ(body.kind, ShapeKind::kConic);
  EXPECT_NEAR(body.radius_bottom, 0.09, kTol);
  EXPECT_NEAR(body.radius_top, 0.012, kTol);
  EXPECT_NEAR(body.z0, 0.015, kTol);
  EXPECT_NEAR(body.z1, 0.315, kTol);
  EXPECT_EQ(scene.materials[body.material].name, "cone_orange");

  const Json landmarks = SceneTruthJson(scene)["landmarks"];
  ASSERT_EQ(landmarks.size(), 1u);  // one per cone, not per shape
  EXPECT_EQ(landmarks[0]["label"], "cone");
  EXPECT_EQ(landmarks[0]["object"], 0);
  EXPECT_NEAR(landmarks[0]["x_m"].get<double>(), 2.0, kTol);
  EXPECT_NEAR(landmarks[0]["y_m"].get<double>(), -0.5, kTol);
  EXPECT_NEAR(landmarks[0]["z_m"].get<double>(), 0.0, kTol);
  EXPECT_NEAR(landmarks[0]["radius_m"].get<double>(), 0.09, kTol);
}

TEST(SceneGeometry, ConeWithoutBasePlate) {
  const Json cone = {{"type", "cone"}, {"center", {0, 0}}, {"base_size_m", 0}, {"height_m", 0.5}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({cone})), "cone.json");
  ASSERT_EQ(scene.shapes.size(), 1u);
  EXPECT_NEAR(scene.shapes[0].z0, 0.0, kTol);
  EXPECT_NEAR(scene.shapes[0].z1, 0.5, kTol);
}

TEST(SceneGeometry, CylinderFootprintContainsTheCircle) {
  const Json cylinder = {{"type", "cylinder"}, {"center", {1.0, 2.0}}, {"radius_m", 0.1}, {"height_m", 0.5}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({cylinder})), "c.json");
  ASSERT_EQ(scene.shapes.size(), 1u);
  const std::vector<Eigen::Vector2d> polygon = ShapeFootprint(scene.shapes[0]);
  EXPECT_EQ(polygon.size(), 32u);
  // Circumscribed: every edge's midpoint is at the radius, every vertex outside it.
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d mid = (polygon[i] + polygon[(i + 1) % polygon.size()]) / 2.0;
    EXPECT_NEAR((mid - Eigen::Vector2d(1.0, 2.0)).norm(), 0.1, 1e-9);
    EXPECT_GT((polygon[i] - Eigen::Vector2d(1.0, 2.0)).norm(), 0.1);
  }
  EXPECT_TRUE(SceneTruthJson(scene)["landmarks"].empty());  // a cylinder is no landmark
}

TEST(SceneGeometry, ChairExpandsIntoLegsSeatAndBack) {
  // Defaults: seat 0.44 x 0.42 at 0.45 m (0.035 m thick), legs r = 0.012 set
  // 0.03 m in from the seat's corners, back 0.4 m high at the chair's -x side.
  const Json chair = {{"type", "chair"}, {"center", {3.0, 0.0}}, {"yaw_deg", 90}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({chair})), "chair.json");
  const std::vector<Shape> shapes = ShapesOf(scene, 0);
  ASSERT_EQ(shapes.size(), 6u);
  ASSERT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(scene.objects[0].label, "chair");

  // Legs at chair-frame (+-0.19, +-0.18); turned 90 deg: world (3 -+ 0.18, +-0.19).
  std::vector<Eigen::Vector2d> expected_legs = {{2.82, 0.19}, {2.82, -0.19}, {3.18, 0.19}, {3.18, -0.19}};
  for (int i = 0; i < 4; ++i) {
    const Shape& leg = shapes[i];
    EXPECT_EQ(leg.kind, ShapeKind::kConic);
    EXPECT_NEAR(leg.radius_bottom, 0.012, kTol);
    EXPECT_NEAR(leg.z0, 0.0, kTol);          // on the floor
    EXPECT_NEAR(leg.z1, 0.45 - 0.035, kTol);  // up to the seat's underside
    EXPECT_EQ(scene.materials[leg.material].name, "metal");
    const Eigen::Vector2d c = FootprintCentroid(leg);
    const auto match = std::find_if(expected_legs.begin(), expected_legs.end(),
                                    [&](const Eigen::Vector2d& e) { return (e - c).norm() < 1e-9; });
    EXPECT_NE(match, expected_legs.end()) << "leg at " << c.transpose();
    if (match != expected_legs.end()) expected_legs.erase(match);
  }

  const Shape& seat = shapes[4];
  EXPECT_EQ(seat.kind, ShapeKind::kBox);
  EXPECT_EQ(scene.materials[seat.material].name, "fabric_dark");
  EXPECT_NEAR(seat.z0, 0.415, kTol);
  EXPECT_NEAR(seat.z1, 0.45, kTol);
  // 0.44 along chair x = world y; 0.42 along world x.
  const Extent e = FootprintExtent(seat);
  EXPECT_NEAR(e.x0, 3.0 - 0.21, kTol);
  EXPECT_NEAR(e.x1, 3.0 + 0.21, kTol);
  EXPECT_NEAR(e.y0, -0.22, kTol);
  EXPECT_NEAR(e.y1, 0.22, kTol);

  // The back: 0.03 m thick at chair-frame x = -0.22 + 0.015 = -0.205, i.e. world y = -0.205.
  const Shape& back = shapes[5];
  EXPECT_NEAR(back.center.x(), 3.0, kTol);
  EXPECT_NEAR(back.center.y(), -0.205, kTol);
  EXPECT_NEAR(back.z0, 0.45, kTol);
  EXPECT_NEAR(back.z1, 0.85, kTol);

  const std::vector<Json> truth = TruthObstaclesOf(SceneTruthJson(scene), 0);
  ASSERT_EQ(truth.size(), 6u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(truth[i]["touches_floor"].get<bool>()) << "leg " << i;
    EXPECT_NEAR(truth[i]["z_range_m"][0].get<double>(), 0.0, kTol);
  }
  EXPECT_FALSE(truth[4]["touches_floor"].get<bool>());  // the seat
  EXPECT_NEAR(truth[4]["z_range_m"][0].get<double>(), 0.415, kTol);
  EXPECT_NEAR(truth[4]["z_range_m"][1].get<double>(), 0.45, kTol);
  EXPECT_FALSE(truth[5]["touches_floor"].get<bool>());  // the back
  for (const Json& o : truth) EXPECT_EQ(o["label"], "chair");
}

TEST(SceneGeometry, ChairWithoutBack) {
  const Json chair = {{"type", "chair"}, {"center", {0, 0}}, {"back_height_m", 0}, {"seat_height_m", 0.3}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({chair})), "chair.json");
  ASSERT_EQ(scene.shapes.size(), 5u);
  EXPECT_NEAR(scene.shapes[4].z0, 0.3 - 0.035, kTol);
}

TEST(SceneGeometry, DeskTopIsElevated) {
  // Defaults: top 0.03 m thick, legs 0.045 m square set in by their own size.
  const Json desk = {{"type", "desk"}, {"center", {1.0, -0.5}}, {"size_m", {1.2, 0.6}}, {"height_m", 0.74}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({desk})), "desk.json");
  const std::vector<Shape> shapes = ShapesOf(scene, 0);
  ASSERT_EQ(shapes.size(), 5u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(shapes[i].z0, 0.0, kTol);
    EXPECT_NEAR(shapes[i].z1, 0.71, kTol);
    EXPECT_NEAR(shapes[i].half_size.x(), 0.0225, kTol);
    // Leg centres at (1 +- 0.555, -0.5 +- 0.255).
    EXPECT_NEAR(std::abs(shapes[i].center.x() - 1.0), 0.555, kTol);
    EXPECT_NEAR(std::abs(shapes[i].center.y() + 0.5), 0.255, kTol);
    EXPECT_EQ(scene.materials[shapes[i].material].name, "metal");
  }
  const Shape& top = shapes[4];
  EXPECT_EQ(scene.materials[top.material].name, "wood");
  const Extent e = FootprintExtent(top);
  EXPECT_NEAR(e.x0, 0.4, kTol);
  EXPECT_NEAR(e.x1, 1.6, kTol);
  EXPECT_NEAR(e.y0, -0.8, kTol);
  EXPECT_NEAR(e.y1, -0.2, kTol);
  const std::vector<Json> truth = TruthObstaclesOf(SceneTruthJson(scene), 0);
  ASSERT_EQ(truth.size(), 5u);
  EXPECT_FALSE(truth[4]["touches_floor"].get<bool>());
  EXPECT_NEAR(truth[4]["z_range_m"][0].get<double>(), 0.71, kTol);
  EXPECT_NEAR(truth[4]["z_range_m"][1].get<double>(), 0.74, kTol);
  EXPECT_TRUE(truth[0]["touches_floor"].get<bool>());
}

TEST(SceneGeometry, PanelAxesAreOrthonormalised) {
  const Json panel = {{"type", "panel"},
                      {"origin", {1.0, 0.0, 0.1}},
                      {"axis_u", {0.0, 2.0, 0.0}},
                      {"axis_v", {0.0, 1.0, 1.0}},
                      {"width_m", 0.5},
                      {"height_m", 0.3}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({panel})), "panel.json");
  ASSERT_EQ(scene.shapes.size(), 1u);
  const Shape& s = scene.shapes[0];
  EXPECT_EQ(s.kind, ShapeKind::kPanel);
  EXPECT_NEAR((s.axis_u - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR((s.axis_v - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, kTol);
  const Json truth = SceneTruthJson(scene)["obstacles"][0];
  EXPECT_NEAR(truth["z_range_m"][0].get<double>(), 0.1, kTol);
  EXPECT_NEAR(truth["z_range_m"][1].get<double>(), 0.4, kTol);
  EXPECT_FALSE(truth["touches_floor"].get<bool>());
}

TEST(SceneGeometry, RugIsAFloorPatchNotAnObstacle) {
  // A rug 0.8 x 0.4 m at (1, 0.5) turned 90 deg: its 0.8 m side along world y,
  // corners (+x,+y), (-x,+y), (-x,-y), (+x,-y) of its frame at (0.8, 0.9),
  // (0.8, 0.1), (1.2, 0.1), (1.2, 0.9).
  const Json rug = {{"type", "rug"},
                    {"center", {1.0, 0.5}},
                    {"size_m", {0.8, 0.4}},
                    {"yaw_deg", 90},
                    {"border_material", "rug_border"},
                    {"border_m", 0.05}};
  const Scene scene = SceneFromJson(SceneJson({kRoom, rug}), "rug.json");
  EXPECT_EQ(scene.shapes.size(), 4u);  // the walls only
  ASSERT_EQ(scene.objects.size(), 5u);
  EXPECT_EQ(scene.objects[4].type, "rug");
  EXPECT_EQ(scene.objects[4].label, "rug");
  ASSERT_EQ(scene.floor_patches.size(), 1u);
  const FloorPatch& patch = scene.floor_patches[0];
  EXPECT_EQ(patch.object, 4);
  EXPECT_EQ(scene.materials[patch.material].name, "rug_red");  // the default
  EXPECT_EQ(scene.materials[patch.border_material].name, "rug_border");
  EXPECT_NEAR(patch.border_m, 0.05, kTol);
  // The bounds are the walls' alone.
  EXPECT_NEAR(scene.bounds_max.x(), 4.12, kTol);

  const Json truth = SceneTruthJson(scene);
  EXPECT_EQ(truth["obstacles"].size(), 4u);
  for (const Json& o : truth["obstacles"]) EXPECT_EQ(o["label"], "wall");
  ASSERT_EQ(truth["floor_patches"].size(), 1u);
  const Json& p = truth["floor_patches"][0];
  EXPECT_EQ(p["label"], "rug");
  EXPECT_EQ(p["object"], 4);
  EXPECT_EQ(p["material"], "rug_red");
  EXPECT_NEAR(p["border_m"].get<double>(), 0.05, kTol);
  const std::vector<Eigen::Vector2d> expected = {{0.8, 0.9}, {0.8, 0.1}, {1.2, 0.1}, {1.2, 0.9}};
  ASSERT_EQ(p["polygon"].size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(p["polygon"][i][0].get<double>(), expected[i].x(), kTol) << "corner " << i;
    EXPECT_NEAR(p["polygon"][i][1].get<double>(), expected[i].y(), kTol) << "corner " << i;
  }
}

TEST(SceneGeometry, RugWithoutBorder) {
  const Json rug = {{"type", "rug"}, {"label", "mat"}, {"center", {0, 0}}, {"size_m", {1.0, 0.6}}, {"material", "carpet_blue"}};
  const Scene scene = SceneFromJson(SceneJson(Json::array({rug})), "rug.json");
  ASSERT_EQ(scene.floor_patches.size(), 1u);
  EXPECT_EQ(scene.floor_patches[0].border_material, -1);
  EXPECT_TRUE(scene.shapes.empty());
  const Json truth = SceneTruthJson(scene);
  EXPECT_TRUE(truth["obstacles"].empty());
  EXPECT_EQ(truth["floor_patches"][0]["label"], "mat");
  EXPECT_NEAR(truth["floor_patches"][0]["border_m"].get<double>(), 0.0, kTol);
  // A scene without rugs still lists none.
  EXPECT_TRUE(SceneTruthJson(SceneFromJson(SceneJson(Json::array({kRoom})), "r.json"))["floor_patches"].empty());
}

// --- Materials, lighting, scan ----------------------------------------------------------------

TEST(SceneMaterials, ColoursAreSrgbAndOverrideTheLibrary) {
  const Json materials = {{"carpet", {{"texture", "plain"}, {"colors", {{1.0, 0.0, 0.5}}}}}};
  const Scene scene = SceneFromJson(SceneJson(Json::array(), materials), "m.json");
  const Scene plain = SceneFromJson(SceneJson(Json::array()), "m.json");
  EXPECT_EQ(scene.materials.size(), plain.materials.size());  // replaced, not added
  const Material& m = scene.materials[scene.floor_material];
  EXPECT_EQ(m.name, "carpet");
  EXPECT_EQ(m.texture, "plain");
  ASSERT_EQ(m.colors.size(), 1u);
  EXPECT_NEAR(m.colors[0][0], 1.0, 1e-6);
  EXPECT_NEAR(m.colors[0][1], 0.0, 1e-6);
  EXPECT_NEAR(m.colors[0][2], 0.2140411, 1e-6);  // ((0.5 + 0.055) / 1.055)^2.4
  EXPECT_NEAR(m.texel_m, 0.004, kTol);           // the default
  EXPECT_TRUE(scene.shapes.empty());
  EXPECT_NEAR(scene.bounds_min.x(), -5.0, kTol);  // no shapes: a 10 m square
}

TEST(SceneMaterials, BuiltinLibrary) {
  const Scene scene = LoadWorld("range");
  for (const char* name : {"carpet", "carpet_blue", "wall_paint", "wall_white", "cardboard", "cardboard_dark",
                           "foam_white", "plastic", "plastic_grey", "paper_tube", "wood", "fabric_dark",
                           "fabric_red", "metal", "cone_orange", "tag_green", "chessboard"}) {
    EXPECT_GE(scene.FindMaterial(name), 0) << name;
  }
  EXPECT_EQ(scene.materials[scene.FindMaterial("cone_orange")].mask_class, "cone");
  EXPECT_EQ(scene.materials[scene.FindMaterial("tag_green")].mask_class, "tag");
  EXPECT_TRUE(scene.materials[scene.FindMaterial("chessboard")].is_chessboard);
}

TEST(SceneMaterials, TextureSizesAndTheirDefaults) {
  const Json materials = {
      {"kitchen", {{"texture", "tiles"}, {"colors", {{0.8, 0.8, 0.8}}}}},
      {"big_tiles", {{"texture", "tiles"}, {"tile_m", 0.6}, {"grout_m", 0.01}, {"colors", {{0.8, 0.8, 0.8}}}}},
      {"oak", {{"texture", "planks"}, {"colors", {{0.6, 0.4, 0.2}}}}},
      {"pine", {{"texture", "planks"}, {"plank_m", 0.2}, {"grout_m", 0}, {"colors", {{0.7, 0.5, 0.3}}}}},
      {"bare", {{"texture", "wall"}, {"baseboard_m", 0}, {"colors", {{0.8, 0.8, 0.8}}}}},
      {"tall", {{"texture", "wall"}, {"baseboard_m", 0.2}, {"colors", {{0.8, 0.8, 0.8}}}}}};
  const Scene scene = SceneFromJson(SceneJson(Json::array(), materials), "m.json");
  const auto material = [&](const char* name) { return scene.materials[scene.FindMaterial(name)]; };
  EXPECT_NEAR(material("kitchen").tile_m, 0.30, kTol);
  EXPECT_NEAR(material("kitchen").grout_m, 0.004, kTol);
  EXPECT_NEAR(material("big_tiles").tile_m, 0.6, kTol);
  EXPECT_NEAR(material("big_tiles").grout_m, 0.01, kTol);
  EXPECT_NEAR(material("oak").plank_m, 0.12, kTol);
  EXPECT_NEAR(material("oak").grout_m, 0.0015, kTol);  // planks: thinner seams by default
  EXPECT_NEAR(material("pine").plank_m, 0.2, kTol);
  EXPECT_NEAR(material("pine").grout_m, 0.0, kTol);
  EXPECT_NEAR(material("bare").baseboard_m, 0.0, kTol);
  EXPECT_NEAR(material("tall").baseboard_m, 0.2, kTol);
  EXPECT_NEAR(material("wall_paint").baseboard_m, 0.08, kTol);  // the library's walls keep 8 cm
  EXPECT_EQ(material("hardwood").texture, "planks");
  EXPECT_EQ(material("floor_tiles").texture, "tiles");
}

TEST(SceneScan, DefaultsAndSteps) {
  Json json = SceneJson(Json::array());
  EXPECT_EQ(SceneFromJson(json, "s.json").scan.steps, 18);
  json["scan"] = {{"step_deg", 30}, {"moves", {{{"forward_m", 0.5}}, {{"forward_m", -0.2}, {"yaw_deg", 45}}}}};
  const Scene scene = SceneFromJson(json, "s.json");
  EXPECT_EQ(scene.scan.steps, 12);  // 360 / step_deg when not given
  ASSERT_EQ(scene.scan.moves.size(), 2u);
  EXPECT_NEAR(scene.scan.moves[0].x(), 0.5, kTol);
  EXPECT_NEAR(scene.scan.moves[0].y(), 0.0, kTol);
  EXPECT_NEAR(scene.scan.moves[1].y(), 45.0, kTol);
}

TEST(SceneLighting, DirectionIsNormalised) {
  Json json = SceneJson(Json::array());
  json["lighting"] = {{"direction", {0.0, 0.0, -2.0}}, {"ambient", 0.7}};
  const Scene scene = SceneFromJson(json, "l.json");
  EXPECT_NEAR((scene.lighting.direction - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, kTol);
  EXPECT_NEAR(scene.lighting.ambient, 0.7, kTol);
  EXPECT_NEAR(scene.lighting.diffuse, 0.45, kTol);
}

// --- Bad input --------------------------------------------------------------------------------

class SceneFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rovio_scene_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(SceneFiles, MalformedJsonText) {
  const std::string path = Write("bad.json", "{\"format\": \"rovio-scene\", \"version\": 1,\n");
  try {
    LoadWorld(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_TRUE(Contains(e.what(), path + ": invalid JSON: ")) << e.what();
  }
}

TEST_F(SceneFiles, NeitherBuiltinNorFile) {
  try {
    LoadWorld((dir_ / "no-such-world").string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(e.what(), "no-such-world")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "cannot open file")) << e.what();
  }
}

TEST_F(SceneFiles, ErrorsNameTheFile) {
  const std::string path = Write("p.json", SceneJson({kRoom, {{"type", "pyramid"}}}).dump());
  try {
    LoadWorld(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "objects[1].type");
  }
}

TEST(SceneErrors, WrongFormat) {
  Json json = SceneJson(Json::array());
  json["format"] = "rovio-params";
  EXPECT_EQ(ErrorOf(json), "test.scene.json: format: expected \"rovio-scene\", found \"rovio-params\"");
  json["format"] = "rovio-scene";
  json["version"] = 2;
  EXPECT_TRUE(Contains(ErrorOf(json), "test.scene.json: version: unsupported version")) << ErrorOf(json);
}

TEST(SceneErrors, UnknownObjectType) {
  const std::string error = ErrorOf(SceneJson({kRoom, {{"type", "pyramid"}, {"center", {1, 0}}}}));
  EXPECT_TRUE(Contains(error, "test.scene.json: objects[1].type: unknown value \"pyramid\"")) << error;
  EXPECT_TRUE(Contains(error, "box|chair|cone|cylinder|desk|panel|room|rug|wall")) << error;
}

TEST(SceneErrors, UnknownKeyInAnObject) {
  const Json box = {{"type", "box"}, {"centre", {1, 0}}, {"size_m", {0.1, 0.1, 0.1}}};
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, box})), "test.scene.json: objects[1].centre: unknown field");
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "room"}, {"x_m", {0, 1}}, {"y_m", {0, 1}}, {"colour", "red"}}})),
            "test.scene.json: objects[0].colour: unknown field");
  Json top = SceneJson(Json::array());
  top["objetcs"] = Json::array();
  EXPECT_EQ(ErrorOf(top), "test.scene.json: objetcs: unknown field");
}

TEST(SceneErrors, UnknownMaterial) {
  const Json box = {{"type", "box"}, {"center", {1, 0}}, {"size_m", {0.1, 0.1, 0.1}}, {"material", "unobtanium"}};
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, box})), "test.scene.json: objects[1].material: unknown material \"unobtanium\"");
  Json json = SceneJson(Json::array());
  json["floor"]["material"] = "lava";
  EXPECT_EQ(ErrorOf(json), "test.scene.json: floor.material: unknown material \"lava\"");
}

TEST(SceneErrors, ColourComponentAboveOne) {
  const Json materials = {{"neon", {{"colors", {{0.2, 0.3, 0.4}, {0.5, 1.2, 0.1}}}}}};
  EXPECT_EQ(ErrorOf(SceneJson(Json::array(), materials)),
            "test.scene.json: materials.neon.colors[1]: components must be in 0..1");
  const Json no_colors = {{"neon", {{"texture", "plain"}}}};
  EXPECT_EQ(ErrorOf(SceneJson(Json::array(), no_colors)), "test.scene.json: materials.neon.colors: missing required field");
  const Json bad_texture = {{"neon", {{"texture", "marble"}, {"colors", {{0, 0, 0}}}}}};
  EXPECT_TRUE(Contains(ErrorOf(SceneJson(Json::array(), bad_texture)), "materials.neon.texture: unknown value \"marble\""));
}

TEST(SceneErrors, TagDoesNotFitOnItsFace) {
  // The +x face of a 0.4 x 0.2 box is 0.2 m wide: a 0.3 m tag sticks out.
  Json box = {{"type", "box"},
              {"center", {1, 0}},
              {"size_m", {0.4, 0.2, 0.3}},
              {"tags", {{{"face", "+x"}, {"width_m", 0.3}, {"height_m", 0.1}}}}};
  std::string error = ErrorOf(SceneJson({kRoom, box}));
  EXPECT_EQ(error, "test.scene.json: objects[1].tags[0].width_m: tag does not fit on its face: it spans u "
                   "-0.15..0.15 m, the face -0.1..0.1 m");
  // Off-centre: u = 0.07 with 0.08 m width reaches 0.11 m on a face of half-width 0.1 m.
  box["tags"] = {{{"face", "+x"}, {"u_m", 0.07}, {"width_m", 0.08}, {"height_m", 0.1}}};
  error = ErrorOf(SceneJson({kRoom, box}));
  EXPECT_TRUE(Contains(error, "objects[1].tags[0].width_m: tag does not fit on its face")) << error;
  // Exactly fitting is fine.
  box["tags"] = {{{"face", "+x"}, {"u_m", 0.05}, {"width_m", 0.1}, {"height_m", 0.3}}};
  EXPECT_NO_THROW(SceneFromJson(SceneJson({kRoom, box}), "fit.json"));
  // Too high: the box is 0.3 m tall, a tag centred at 0.28 m and 0.1 m high reaches 0.33 m.
  box["tags"] = {{{"face", "-y"}, {"width_m", 0.1}, {"height_m", 0.1}, {"z_m", 0.28}}};
  error = ErrorOf(SceneJson({kRoom, box}));
  EXPECT_EQ(error, "test.scene.json: objects[1].tags[0].height_m: tag does not fit on its face: it spans z "
                   "0.23..0.33 m, the face 0..0.3 m");
  box["tags"] = {{{"face", "top"}, {"width_m", 0.1}, {"height_m", 0.1}}};
  EXPECT_TRUE(Contains(ErrorOf(SceneJson({kRoom, box})), "objects[1].tags[0].face: unknown value \"top\""));
}

TEST(SceneErrors, RoomMinNotBelowMax) {
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "room"}, {"x_m", {4.0, 0.0}}, {"y_m", {-1.0, 1.0}}}})),
            "test.scene.json: objects[0].x_m: expected [min, max] with min < max");
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "room"}, {"x_m", {0.0, 4.0}}, {"y_m", {1.0, 1.0}}}})),
            "test.scene.json: objects[0].y_m: expected [min, max] with min < max");
}

TEST(SceneErrors, OtherRangesAndShapes) {
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "box"}, {"center", {1, 0}}, {"size_m", {0.1, 0.1}}}})),
            "test.scene.json: objects[0].size_m: expected 3 numbers, found 2");
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "cylinder"}, {"center", {1, 0}}, {"height_m", 1}}})),
            "test.scene.json: objects[0].radius_m: missing required field");
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "wall"}, {"from", {1, 0}}, {"to", {1, 0}}}})),
            "test.scene.json: objects[0].to: wall has no length");
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "cone"}, {"center", {1, 0}}, {"base_size_m", 0.1}}})),
            "test.scene.json: objects[0].base_size_m: base plate narrower than the cone");
  EXPECT_EQ(ErrorOf(SceneJson({{{"type", "desk"}, {"center", {1, 0}}, {"size_m", {1, 1}}, {"height_m", 0.2},
                                {"top_thickness_m", 0.3}}})),
            "test.scene.json: objects[0].top_thickness_m: desk top thicker than the desk is high");
  EXPECT_EQ(ErrorOf(SceneJson({"not an object"})), "test.scene.json: objects[0]: expected an object, found string");
  Json json = SceneJson(Json::array());
  json["lighting"] = {{"direction", {0, 0, 1}}};
  EXPECT_EQ(ErrorOf(json), "test.scene.json: lighting.direction: light must travel downwards (z < 0)");
  json = SceneJson(Json::array());
  json["scan"] = {{"moves", {{{"yaw_deg", 10}}}}};
  EXPECT_EQ(ErrorOf(json), "test.scene.json: scan.moves[0].forward_m: missing required field");
}

TEST(SceneErrors, TextureSizeFields) {
  const auto error_of_material = [](const Json& material) {
    return ErrorOf(SceneJson(Json::array(), {{"m", material}}));
  };
  EXPECT_EQ(error_of_material({{"texture", "carpet"}, {"tile_m", 0.3}, {"colors", {{0, 0, 0}}}}),
            "test.scene.json: materials.m.tile_m: only read by texture \"tiles\" (this material's is \"carpet\")");
  EXPECT_EQ(error_of_material({{"texture", "tiles"}, {"baseboard_m", 0.1}, {"colors", {{0, 0, 0}}}}),
            "test.scene.json: materials.m.baseboard_m: only read by texture \"wall\" (this material's is \"tiles\")");
  EXPECT_EQ(error_of_material({{"texture", "wall"}, {"grout_m", 0.01}, {"colors", {{0, 0, 0}}}}),
            "test.scene.json: materials.m.grout_m: only read by texture \"planks\" or \"tiles\" (this material's is \"wall\")");
  EXPECT_EQ(error_of_material({{"plank_m", 0.1}, {"colors", {{0, 0, 0}}}}),
            "test.scene.json: materials.m.plank_m: only read by texture \"planks\" (this material's is \"plain\")");
  EXPECT_TRUE(Contains(error_of_material({{"texture", "wall"}, {"baseboard_m", -0.1}, {"colors", {{0, 0, 0}}}}),
                       "test.scene.json: materials.m.baseboard_m: value -0.1 is outside [0, 1]"));
  EXPECT_TRUE(Contains(error_of_material({{"texture", "tiles"}, {"tile_m", 0.01}, {"colors", {{0, 0, 0}}}}),
                       "test.scene.json: materials.m.tile_m: value 0.01 is outside [0.02, 2]"));
  // 0.1 m tiles with 3 cm grout: a joint wider than a quarter of the tile.
  EXPECT_EQ(error_of_material({{"texture", "tiles"}, {"tile_m", 0.1}, {"grout_m", 0.03}, {"colors", {{0, 0, 0}}}}),
            "test.scene.json: materials.m.grout_m: joint of 0.03 m is wider than a quarter of the tile (tile_m 0.1 m)");
  EXPECT_EQ(error_of_material({{"texture", "planks"}, {"plank_m", 0.04}, {"grout_m", 0.02}, {"colors", {{0, 0, 0}}}}),
            "test.scene.json: materials.m.grout_m: joint of 0.02 m is wider than a quarter of the plank (plank_m 0.04 m)");
  EXPECT_TRUE(Contains(error_of_material({{"texture", "planks"}, {"seam_m", 0.002}, {"colors", {{0, 0, 0}}}}),
                       "materials.m.seam_m: unknown field"));
}

TEST(SceneErrors, RugFields) {
  const Json rug = {{"type", "rug"}, {"center", {1, 0}}, {"size_m", {1.0, 0.6}}};
  Json bad = rug;
  bad["border_m"] = 0.1;
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, bad})), "test.scene.json: objects[1].border_m: a border needs a border_material");
  bad = rug;
  bad["border_material"] = "rug_border";
  bad["border_m"] = 0.3;  // half the 0.6 m side
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, bad})),
            "test.scene.json: objects[1].border_m: border of 0.3 m leaves no middle on a rug 1 x 0.6 m");
  bad = rug;
  bad["border_material"] = "lava";
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, bad})), "test.scene.json: objects[1].border_material: unknown material \"lava\"");
  bad = rug;
  bad["height_m"] = 0.01;  // a rug is flat
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, bad})), "test.scene.json: objects[1].height_m: unknown field");
  bad = rug;
  bad["size_m"] = {1.0, 0.6, 0.01};
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, bad})), "test.scene.json: objects[1].size_m: expected 2 numbers, found 3");
  bad = rug;
  bad.erase("center");
  EXPECT_EQ(ErrorOf(SceneJson({kRoom, bad})), "test.scene.json: objects[1].center: missing required field");
}

}  // namespace
}  // namespace rovio
