#pragma once

// Built-in scene, material and robot files, embedded at build time from
// datasets/worlds/*.json and datasets/robots/*.json (see datasets/CMakeLists.txt).

#include <string>
#include <vector>

namespace rovio {

const char* BuiltinMaterialsJson();

// A built-in world: its name (as --world takes it) and its scene JSON.
struct BuiltinWorldFile {
  const char* name;
  const char* json;
};

// The built-in worlds in the order --help lists them: lab, arena, range, then
// the rooms of other kinds (docs/synthetic_world.md).
const std::vector<BuiltinWorldFile>& BuiltinWorldFiles();

// Built-in robots by name ("rovio-a", "rovio-b"); "" when unknown.
std::vector<std::string> BuiltinRobotNames();
std::string BuiltinRobotJson(const std::string& name);

}  // namespace rovio
