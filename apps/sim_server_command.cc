#include "apps/sim_server_command.h"

#include <pthread.h>
#include <signal.h>

#include <iostream>
#include <memory>

#include "robot/sim_rovio.h"

namespace rovio {
namespace {

struct SimServerArgs {
  SimRovioOptions options;
  int port = 8080;
  double turn_error_deg = 3.0;
  bool quiet = false;
};

void RunSimServer(SimServerArgs& args) {
  args.options.motion.turn_error_deg = args.turn_error_deg;
  args.options.log_requests = !args.quiet;
  // SIGINT and SIGTERM are waited for below: block them before any thread
  // starts, so that the server's threads inherit the mask and never take them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  SimRovio sim(args.options);
  const int port = sim.Start(args.port);
  // After the checks: bad input stays one line on stderr.
  if (!args.quiet) std::cerr << "sim-server: world " << args.options.world << ", robot " << args.options.robot << "\n";
  std::cout << "listening on http://127.0.0.1:" << port << std::endl;
  int received = 0;
  sigwait(&stop_signals, &received);
  if (!args.quiet) std::cerr << "sim-server: " << (received == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping\n";
  sim.Stop();
}

}  // namespace

void RegisterSimServerCommand(CLI::App& app) {
  auto args = std::make_shared<SimServerArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sim-server",
      "Serve a simulated Rovio (the synthetic world behind the robot's HTTP API) on 127.0.0.1 until SIGINT/SIGTERM.");
  cmd->add_option("--world", args->options.world, "World: a built-in name or a scene JSON file")->capture_default_str();
  cmd->add_option("--robot", args->options.robot, "Robot: a built-in name or a parameter file")->capture_default_str();
  cmd->add_option("--port", args->port, "Port on 127.0.0.1 (0: a free one; the port is printed on stdout)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "Random seed: same seed and requests, same replies")->capture_default_str();
  cmd->add_option("--user", args->options.user, "Turn user checking on with this user (needs --password)");
  cmd->add_option("--password", args->options.password, "The user's password");
  cmd->add_option("--turn-error-deg", args->turn_error_deg, "Standard deviation of a 20-degree turn's error")
      ->check(CLI::Range(0.0, 45.0))
      ->capture_default_str();
  cmd->add_option("--loss", args->options.loss, "Probability that a ManualDrive command is acknowledged and not done")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--latency-ms", args->options.latency_ms, "Delay added before every reply")
      ->check(CLI::Range(0, 60000))
      ->capture_default_str();
  cmd->add_option("--truth-log", args->options.truth_log, "Write the true pose and head of every snapshot (JSON lines)");
  cmd->add_flag("--quiet", args->quiet, "No progress or request lines on stderr");
  cmd->callback([args]() { RunSimServer(*args); });
}

}  // namespace rovio
