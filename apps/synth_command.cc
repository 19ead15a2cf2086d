#include "apps/synth_command.h"

#include <charconv>
#include <cstdint>
#include <iostream>
#include <memory>
#include <sstream>

#include "core/atomic_file.h"
#include "core/output_lock.h"
#include "datasets/builtin_data.h"
#include "datasets/scene.h"
#include "datasets/synth.h"

namespace rovio {
namespace {

struct SynthArgs {
  std::string out_dir;
  bool list_worlds = false;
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
  // Required unless --list-worlds (checked in the callback).
  synth->add_option("OUT_DIR", args->out_dir, "Output folder (must be empty or absent, unless --force)");
  synth->add_flag("--list-worlds", args->list_worlds, "Print the built-in world names, one a line, and exit");
  synth->add_option("--robot", args->options.robot,
                    "True robot: built-in name (" + JoinNames(BuiltinRobotNames()) + ") or a parameter file")
      ->capture_default_str();
  synth->add_option("--world", args->options.world,
                    "World: built-in name (" + JoinNames(BuiltinWorldNames()) + ") or a scene JSON file")
      ->capture_default_str();
  synth->add_option("--sets", args->sets,
                    "Comma-separated sets to render (also: forward, the image pairs of ranging by magnification, "
                    "with scan)")
      ->capture_default_str();
  synth->add_option("--forward-m", args->options.forward_m,
                    "forward set: straight drive between the two images of a pair, metres")
      ->check(CLI::Range(0.01, 2.0))
      ->capture_default_str();
  synth->add_option("--forward-every", args->options.forward_every,
                    "forward set: a pair at every n-th step of each scan station (0, n, 2n, ...)")
      ->check(CLI::Range(1, 360))
      ->capture_default_str();
  synth->add_option("--seed", args->options.seed, "Random seed (same seed, same bytes)")
      ->transform(CLI::Validator(
          [](std::string& text) {
            // CLI11 reads the seed with strtoull(base 0): "-1" would wrap to 2^64 - 1,
            // "010" be octal and an overflow saturate. Accept decimal 0..2^64-1 only.
            uint64_t value = 0;
            const char* end = text.data() + text.size();
            const auto [ptr, error] = std::from_chars(text.data(), end, value);
            if (text.empty() || text[0] == '-' || error != std::errc() || ptr != end) {
              return "expected an integer in [0, 18446744073709551615], found \"" + text + "\"";
            }
            text = std::to_string(value);  // canonical decimal, so "010" stays ten
            return std::string();
          },
          ""))
      ->capture_default_str();
  synth->add_option("--jpeg-quality", args->options.jpeg_quality, "JPEG quality of noisy renders")
      ->check(CLI::Range(10, 100))
      ->capture_default_str();
  synth->add_option("--threads", args->options.threads, "Render threads (0: all cores)")->check(CLI::Range(0, 256));
  synth->add_flag("--clean", args->options.clean, "No noise, lens distortion or JPEG (exact geometry)");
  synth->add_flag("--force", args->options.force, "Replace a non-empty output folder");
  synth->add_flag("--quiet", args->options.quiet, "No progress on stderr");
  synth->callback([args]() {
    if (args->list_worlds) {
      for (const std::string& name : BuiltinWorldNames()) std::cout << name << "\n";
      std::cout << std::flush;
      return;
    }
    if (args->out_dir.empty()) throw CLI::RequiredError("OUT_DIR");
    args->options.sets = SplitSets(args->sets);
    const OutputLock lock(args->out_dir);  // one run per output folder (docs/outputs.md)
    RemoveStaleStagingFolders(args->out_dir);  // OUT.partial-PID / OUT.old-PID of killed runs
    const SynthSummary summary = Synthesize(args->out_dir, args->options);
    std::cout << FormatSynthSummary(summary) << std::flush;
  });
}

}  // namespace rovio
