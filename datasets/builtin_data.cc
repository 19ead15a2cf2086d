#include "datasets/builtin_data.h"

namespace rovio {
namespace embedded {
extern const char* const materials;
extern const char* const world_lab;
extern const char* const world_arena;
extern const char* const world_range;
extern const char* const robot_a;
extern const char* const robot_b;
}  // namespace embedded

const char* BuiltinMaterialsJson() { return embedded::materials; }
const char* BuiltinWorldLabJson() { return embedded::world_lab; }
const char* BuiltinWorldArenaJson() { return embedded::world_arena; }
const char* BuiltinWorldRangeJson() { return embedded::world_range; }

std::vector<std::string> BuiltinRobotNames() { return {"rovio-a", "rovio-b"}; }

std::string BuiltinRobotJson(const std::string& name) {
  if (name == "rovio-a") return embedded::robot_a;
  if (name == "rovio-b") return embedded::robot_b;
  return "";
}

}  // namespace rovio
