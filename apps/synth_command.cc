#include "apps/synth_command.h"

#include <iostream>
#include <memory>
#include <sstream>

#include "datasets/builtin_data.h"
#include "datasets/scene.h"
#include "datasets/synth.h"

namespace rovio {
namespace {

struct SynthArgs {
  std::string out_dir;
  std::string sets = "calibration,chessboard,scan,colors";
  SynthOptions options;
};

std::set<std::string> SplitSets(const std::string& text) {
  std::set<std::string> sets;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) sets.insert(item);
  }
  return sets;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

void RegisterSynthCommand(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* synth = app.add_subcommand(
      "synth", "Render a synthetic Rovio dataset with exact ground truth (calibration, chessboard, scan, colors).");
  synth->add_option("OUT_DIR", args->out_dir, "Output folder (must be empty or absent, unless --force)")->required();
  synth->add_option("--robot", args->options.robot,
                    "True robot: built-in name (" + JoinNames(BuiltinRobotNames()) + ") or a parameter file")
      ->capture_default_str();
  synth->add_option("--world", args->options.world,
                    "World: built-in name (" + JoinNames(BuiltinWorldNames()) + ") or a scene JSON file")
      ->capture_default_str();
  synth->add_option("--sets", args->sets, "Comma-separated sets to render")->capture_default_str();
  synth->add_option("--seed", args->options.seed, "Random seed (same seed, same bytes)")->capture_default_str();
  synth->add_option("--jpeg-quality", args->options.jpeg_quality, "JPEG quality of noisy renders")
      ->check(CLI::Range(10, 100))
      ->capture_default_str();
  synth->add_option("--threads", args->options.threads, "Render threads (0: all cores)")->check(CLI::Range(0, 256));
  synth->add_flag("--clean", args->options.clean, "No noise, lens distortion or JPEG (exact geometry)");
  synth->add_flag("--force", args->options.force, "Replace a non-empty output folder");
  synth->add_flag("--quiet", args->options.quiet, "No progress on stderr");
  synth->callback([args]() {
    args->options.sets = SplitSets(args->sets);
    const SynthSummary summary = Synthesize(args->out_dir, args->options);
    std::cout << FormatSynthSummary(summary) << std::flush;
  });
}

}  // namespace rovio
