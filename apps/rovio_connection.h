#pragma once

// The options every command that talks to a Rovio shares (--rovio, --user,
// --password) and the camera settings the workbench's parameter files are
// calibrated for (docs/robot.md).

#include <CLI/CLI.hpp>

#include <string>

#include "robot/rovio_client.h"

namespace rovio {

struct RovioConnectionArgs {
  std::string rovio;  // HOST[:PORT] or http://HOST[:PORT]
  std::string user;
  std::string password;
  // No completion signal: how long a head move and a 20-degree turn are waited for.
  double head_wait_s = 1.0;
  double turn_wait_s = 0.6;
  double timeout_s = 2.0;  // per try (connecting, each read); a whole try is cut at twice this
};

void AddRovioConnectionOptions(CLI::App& cmd, RovioConnectionArgs& args);

// Client options from the arguments; InputError for a bad address or a user without a password.
RovioClientOptions RovioClientOptionsFrom(const RovioConnectionArgs& args);

// 640 x 480 (SetResolution(3)), the least compression, the default brightness.
void SetWorkbenchCamera(RovioClient& client);

}  // namespace rovio
