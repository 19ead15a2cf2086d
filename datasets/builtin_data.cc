#include "datasets/builtin_data.h"

namespace rovio {
namespace embedded {
extern const char* const materials;
extern const char* const world_lab;
extern const char* const world_arena;
extern const char* const world_range;
extern const char* const world_baseboard_dark;
extern const char* const world_baseboard_light;
extern const char* const world_bare_walls;
extern const char* const world_hardwood;
extern const char* const world_tiles;
extern const char* const world_rug;
extern const char* const world_dim;
extern const char* const world_bright;
extern const char* const world_legs;
extern const char* const world_clutter;
extern const char* const world_distractors;
extern const char* const robot_a;
extern const char* const robot_b;
}  // namespace embedded

const char* BuiltinMaterialsJson() { return embedded::materials; }

const std::vector<BuiltinWorldFile>& BuiltinWorldFiles() {
  static const std::vector<BuiltinWorldFile> worlds = {
      {"lab", embedded::world_lab},
      {"arena", embedded::world_arena},
      {"range", embedded::world_range},
      {"baseboard-dark", embedded::world_baseboard_dark},
      {"baseboard-light", embedded::world_baseboard_light},
      {"bare-walls", embedded::world_bare_walls},
      {"hardwood", embedded::world_hardwood},
      {"tiles", embedded::world_tiles},
      {"rug", embedded::world_rug},
      {"dim", embedded::world_dim},
      {"bright", embedded::world_bright},
      {"legs", embedded::world_legs},
      {"clutter", embedded::world_clutter},
      {"distractors", embedded::world_distractors},
  };
  return worlds;
}

std::vector<std::string> BuiltinRobotNames() { return {"rovio-a", "rovio-b"}; }

std::string BuiltinRobotJson(const std::string& name) {
  if (name == "rovio-a") return embedded::robot_a;
  if (name == "rovio-b") return embedded::robot_b;
  return "";
}

}  // namespace rovio
