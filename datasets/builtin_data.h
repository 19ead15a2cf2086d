#pragma once

// Built-in scene, material and robot files, embedded at build time from
// datasets/worlds/*.json and datasets/robots/*.json (see datasets/CMakeLists.txt).

#include <string>
#include <vector>

namespace rovio {

const char* BuiltinMaterialsJson();
const char* BuiltinWorldLabJson();
const char* BuiltinWorldArenaJson();
const char* BuiltinWorldRangeJson();

// Built-in robots by name ("rovio-a", "rovio-b"); "" when unknown.
std::vector<std::string> BuiltinRobotNames();
std::string BuiltinRobotJson(const std::string& name);

}  // namespace rovio
