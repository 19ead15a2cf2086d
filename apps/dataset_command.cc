#include "apps/dataset_command.h"

#include <iostream>
#include <memory>
#include <sstream>

#include "apps/command_exit.h"
#include "datasets/calibration_import.h"
#include "datasets/color_import.h"
#include "datasets/dataset_check.h"

namespace rovio {
namespace {

// Progress on stderr unless quiet; notes and warnings always.
std::function<void(const std::string&)> ProgressSink(bool quiet) {
  if (quiet) return {};
  return [](const std::string& line) { std::cerr << line << "\n"; };
}

std::function<void(const std::string&)> WarningSink(const std::string& command) {
  return [command](const std::string& line) { std::cerr << "rovio dataset " << command << ": " << line << "\n"; };
}

void RegisterImportColors(CLI::App& parent) {
  auto options = std::make_shared<ColorImportOptions>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* cmd = parent.add_subcommand(
      "import-colors",
      "Photographs and their labels (LabelMe JSON files, a COCO file, or a folder of <stem>.<class>.png masks) into "
      "a dataset of colors frames: images, 0/255 masks per class and manifest.json.");
  cmd->add_option("IMAGES", options->images, "The photographs (any size; PNG or JPEG)")->required();
  cmd->add_option("--labels", options->labels,
                  "A LabelMe or COCO .json file, or a folder of LabelMe files or of <stem>.<class>.png masks")
      ->required();
  cmd->add_option("--out", options->out, "The dataset folder to write")->required();
  cmd->add_option("--split", options->split, "auto: every fifth image held out as test, balanced by class; none")
      ->check(CLI::IsMember({"auto", "none"}))
      ->capture_default_str();
  cmd->add_option("--classes", options->classes, "Classes to keep, comma-separated (default: every label)")
      ->delimiter(',');
  cmd->add_flag("--force", options->force, "Replace a non-empty --out folder");
  cmd->add_flag("--quiet", *quiet, "No progress on stderr");
  cmd->callback([options, quiet]() {
    options->progress = ProgressSink(*quiet);
    options->warn = WarningSink("import-colors");
    const ColorImportSummary s = ImportColors(*options);
    std::ostringstream out;
    out << "rovio dataset import-colors: " << s.images << " colors frames from " << s.format << " labels in "
        << options->out << " (" << s.train << " train / " << s.test << " test)\n";
    for (const std::string& c : s.classes) {
      const auto it = s.frames_with_class.find(c);
      out << "  class " << c << ": in " << (it == s.frames_with_class.end() ? 0 : it->second) << " frames\n";
    }
    std::cout << out.str() << std::flush;
  });
}

void RegisterImportCalibration(CLI::App& parent) {
  auto options = std::make_shared<CalibrationImportOptions>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* cmd = parent.add_subcommand(
      "import-calibration",
      "Photographs of an obstacle at measured distances into a dataset of calibration frames, the head and the "
      "distance read from each file name or from a table.");
  cmd->add_option("IMAGES", options->images, "The photographs (optional with --table: then every image it names)");
  cmd->add_option("--out", options->out, "The dataset folder to write")->required();
  CLI::Option* names = cmd->add_option(
      "--from-names", options->from_names,
      "File-name pattern, e.g. \"{head}_{distance_cm}cm.jpg\": {head} {distance_m} {distance_cm} {distance_mm} "
      "{distance_in} {distance_ft} {obstacle} {placement} and * (any text)");
  CLI::Option* table = cmd->add_option("--table", options->table,
                                       "CSV image,head,distance_m[,obstacle] (header optional; image paths relative "
                                       "to the table)");
  names->excludes(table);
  cmd->add_flag("--force", options->force, "Replace a non-empty --out folder");
  cmd->add_flag("--quiet", *quiet, "No progress on stderr");
  cmd->callback([options, quiet]() {
    options->progress = ProgressSink(*quiet);
    options->warn = WarningSink("import-calibration");
    const CalibrationImportSummary s = ImportCalibration(*options);
    std::ostringstream out;
    out << "rovio dataset import-calibration: " << s.frames << " calibration frames (" << s.placements
        << " placements) in " << options->out << "\n";
    for (const auto& [head, distances] : s.distances_per_head) {
      out << "  head " << head << ": " << distances.size() << " frames, " << distances.front() << "-"
          << distances.back() << " m\n";
    }
    std::cout << out.str() << std::flush;
  });
}

void RegisterCheck(CLI::App& parent) {
  auto dir = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* cmd = parent.add_subcommand(
      "check",
      "Every problem of a dataset at once, one line each (file, field, problem), then a summary: frames per set, "
      "head, split and class, image sizes, distance coverage. Exit 1 when there are problems.");
  cmd->add_option("DATASET", *dir, "The dataset folder (holding manifest.json)")->required();
  cmd->add_flag("--quiet", *quiet, "No progress on stderr");
  cmd->callback([dir, quiet]() {
    const DatasetCheckResult r = CheckDataset(*dir, ProgressSink(*quiet));
    for (const DatasetProblem& p : r.problems) std::cout << p.Line() << "\n";
    std::cout << r.summary << std::flush;
    if (!r.problems.empty()) {
      throw CommandExit(1, "dataset check: " + std::to_string(r.problems.size()) + " problems in " + *dir);
    }
    std::cout << "no problems\n" << std::flush;
  });
}

}  // namespace

void RegisterDatasetCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("dataset", "Import photographs and labels into datasets, and check datasets.");
  cmd->require_subcommand(1);
  RegisterImportColors(*cmd);
  RegisterImportCalibration(*cmd);
  RegisterCheck(*cmd);
}

}  // namespace rovio
