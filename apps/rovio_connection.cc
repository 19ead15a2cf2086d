#include "apps/rovio_connection.h"

#include "core/error.h"

namespace rovio {

void AddRovioConnectionOptions(CLI::App& cmd, RovioConnectionArgs& args) {
  cmd.add_option("--rovio", args.rovio, "The robot: HOST[:PORT] or http://HOST[:PORT]")->required();
  cmd.add_option("--user", args.user, "User, when the robot's user checking is on (needs --password)");
  cmd.add_option("--password", args.password, "The user's password (sent in the Authorization header only)");
  cmd.add_option("--head-wait", args.head_wait_s, "Seconds a head move is waited for (the Rovio's: 1 s end to end)")
      ->check(CLI::Range(0.05, 10.0))
      ->capture_default_str();
  // A 20-degree turn that comes out 4 sigma long (32 degrees, at 57 deg/s)
  // still ends before the next image: a picture taken mid-turn hides a lost
  // turn after it.
  cmd.add_option("--turn-wait", args.turn_wait_s, "Seconds a 20-degree turn is waited for (the Rovio's take ~0.35 s)")
      ->check(CLI::Range(0.05, 10.0))
      ->capture_default_str();
  cmd.add_option("--timeout", args.timeout_s,
                 "Seconds a request may wait to connect and for each read (a whole try: twice this); "
                 "a request is tried 3 times")
      ->check(CLI::Range(0.1, 120.0))
      ->capture_default_str();
}

RovioClientOptions RovioClientOptionsFrom(const RovioConnectionArgs& args) {
  if (args.user.empty() != args.password.empty()) {
    throw InputError("", "--user", "give both --user and --password, or neither");
  }
  RovioClientOptions options;
  options.address = ParseRovioAddress(args.rovio);
  options.user = args.user;
  options.password = args.password;
  options.head_wait_s = args.head_wait_s;
  options.turn_wait_s = args.turn_wait_s;
  options.timeout_s = args.timeout_s;
  return options;
}

void SetWorkbenchCamera(RovioClient& client) {
  client.SetResolution(3);
  client.SetCompression(2);
  client.SetBrightness(6);
}

}  // namespace rovio
