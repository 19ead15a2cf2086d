#pragma once

#include <stdexcept>
#include <string>

namespace rovio {

// A command that ends early on purpose (not bad input, not a failure): main
// prints the message (when not empty) on stderr and exits with `code`.
class CommandExit : public std::runtime_error {
 public:
  CommandExit(int code, const std::string& message) : std::runtime_error(message), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

// `rovio capture ...` stopped by its operator (end of input): exit 3.
inline constexpr int kExitStopped = 3;

}  // namespace rovio
