#pragma once

// Where a report came from (run.json): SHA-256 of the input files (OpenSSL's
// libcrypto), the command line, the tool's version, UTC times.

#include <string>
#include <vector>

#include "core/json_fields.h"

namespace rovio {

inline constexpr const char* kToolVersion = "rovio 0.1.0";

// Lower-case hex SHA-256 of the file's bytes; InputError naming the file when
// it cannot be read.
std::string Sha256OfFile(const std::string& path);
std::string Sha256OfBytes(const std::string& bytes);

// "2026-12-16T17:04:05Z"
std::string UtcNow();

// The process's own command line, kept by main() for run.json.
void RememberCommandLine(int argc, char** argv);
const std::vector<std::string>& RememberedCommandLine();

// argv as one line, each argument shell-quoted where it needs it.
std::string CommandLine(const std::vector<std::string>& arguments);

}  // namespace rovio
