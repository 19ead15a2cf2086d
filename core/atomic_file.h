#pragma once

#include <string>

#include "core/json_fields.h"

namespace rovio {

// Writes `bytes` to `path` through a temporary file in the same folder and a
// rename, so a reader never sees a half-written file. Throws InputError on failure.
void WriteFileAtomic(const std::string& path, const std::string& bytes);

// Pretty-printed JSON (2-space indent, trailing newline), written atomically.
void WriteJsonAtomic(const std::string& path, const Json& json);

std::string ReadFileBytes(const std::string& path);

}  // namespace rovio
