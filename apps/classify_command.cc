#include "apps/classify_command.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "classify/color_report.h"
#include "core/atomic_file.h"
#include "core/color_table.h"
#include "core/error.h"
#include "core/input_limits.h"
#include "core/output_lock.h"
#include "core/robot_params.h"
#include "core/target_finding.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

struct ClassifyArgs {
  std::string params;
  std::string out;
  std::string head = "down";
  std::vector<std::string> images;
  bool quiet = false;
};

void WritePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InputError(path.string(), "", "cannot encode PNG");
  WriteFileAtomic(path.string(), std::string(bytes.begin(), bytes.end()));
}

std::string TargetText(const Target& t) {
  char text[96];
  if (!t.accepted) {
    // The reason without its numbers (targets.json has them).
    const std::string reason = t.rejected_because.substr(0, t.rejected_because.find(" ("));
    std::snprintf(text, sizeof text, "%s? %s", t.blob.class_name.c_str(), reason.c_str());
  } else if (t.located) {
    std::snprintf(text, sizeof text, "%s %.2f m, %.0f deg", t.blob.class_name.c_str(), t.distance_m, t.bearing_deg);
  } else {
    std::snprintf(text, sizeof text, "%s: not located", t.blob.class_name.c_str());
  }
  return text;
}

// The image with the classes tinted, each blob boxed and labelled with its position.
cv::Mat Overlay(const cv::Mat& image, const TargetFindingResult& result, const ColorTable& table) {
  const std::vector<cv::Vec3b> colors = LabelDisplayColors(table.classes());
  cv::Mat out = TintLabels(image, result.cleaned, colors);
  for (const Target& t : result.targets) {
    const cv::Vec3b c = colors[t.blob.label];
    // A rejected blob (its colour, not its shape) is boxed thin and grey.
    const cv::Scalar colour = t.accepted ? cv::Scalar(c[0], c[1], c[2]) : cv::Scalar(160, 160, 160);
    cv::rectangle(out, t.blob.box, colour, t.accepted ? 2 : 1);
    for (const cv::Point2d& p : t.base_px)
      cv::circle(out, cv::Point(cvRound(p.x), cvRound(p.y)), 1, cv::Scalar(255, 0, 255), cv::FILLED);
    const cv::Point centroid(cvRound(t.blob.centroid_px.x), cvRound(t.blob.centroid_px.y));
    if (t.accepted) cv::drawMarker(out, centroid, cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 10, 2);
    const std::string text = TargetText(t);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &baseline);
    cv::Point at(t.blob.box.x, t.blob.box.y - 6);
    if (at.y - size.height < 0) at.y = t.blob.box.y + t.blob.box.height + size.height + 6;
    if (at.y > out.rows - 2) at.y = t.blob.box.y + size.height + 4;
    at.x = std::clamp(at.x, 0, std::max(0, out.cols - size.width - 4));
    cv::rectangle(out, {at.x - 2, at.y - size.height - 3}, {at.x + size.width + 2, at.y + baseline},
                  cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(out, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return out;
}

void Run(const ClassifyArgs& args) {
  // Every input is read and checked before anything is written.
  const RobotParams params = LoadRobotParams(args.params);
  const ColorsSection colors = LoadColorsSection(params, args.params);
  const Head head = ParseHead(args.head, "", "--head");
  std::map<std::string, std::string> stems;
  std::vector<cv::Mat> images;
  for (const std::string& path : args.images) {
    const std::string stem = fs::path(path).stem().string();
    if (!stems.emplace(stem, path).second) {
      throw InputError(path, "", "has the same file stem as " + stems[stem] + " (their outputs would collide)");
    }
    if (!fs::is_regular_file(path)) throw InputError(path, "", "cannot read image: no such file");
    CheckImageSizeLimit(path);
    cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(path, "", "cannot read image (not an image file, or damaged)");
    images.push_back(std::move(image));
  }
  if (fs::exists(args.out) && !fs::is_directory(args.out))
    throw InputError(args.out, "--out", "exists and is not a folder");
  const OutputLock out_lock(args.out);  // one run per output folder (docs/outputs.md)

  const TargetFinder finder(params, colors);
  std::vector<TargetFindingResult> results;
  bool said_sizes = false;
  for (size_t i = 0; i < images.size(); ++i) {
    results.push_back(finder.Find(images[i], head));
    // Said once, not per image: masks and blobs are still written for every image.
    if (!results.back().geometry && !said_sizes) {
      said_sizes = true;
      std::cerr << "classify: " << args.images[i] << ": image is " << images[i].cols << "x" << images[i].rows
                << ", " << args.params << " is for " << params.width << "x" << params.height
                << ": target positions skipped for images of another size (masks and blobs are written)\n";
    }
    if (!args.quiet) {
      std::cerr << "classify: " << args.images[i] << ": " << results.back().targets.size() << " targets\n";
    }
  }

  // The folder as one output: staged, then swapped into place (docs/outputs.md).
  StagedDir stage(args.out);
  const fs::path out(stage.dir());
  Json files = Json::array();
  size_t located = 0, found = 0, rejected = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string stem = fs::path(args.images[i]).stem().string();
    const TargetFindingResult& r = results[i];
    for (int label = 1; label <= colors.table.class_count(); ++label) {
      const std::string name = stem + "." + colors.table.classes()[label - 1];
      WritePng(out / (name + ".png"), LabelMask(r.accepted, label));
      WritePng(out / (name + ".colour.png"), LabelMask(r.labels, label));
    }
    WritePng(out / (stem + ".overlay.png"), Overlay(images[i], r, colors.table));
    Json targets = Json::array();
    for (const Target& t : r.targets) {
      targets.push_back(TargetToJson(t));
      found += t.accepted;
      rejected += !t.accepted;
      located += t.located;
    }
    Json pixels = Json::object(), accepted_pixels = Json::object();
    for (int label = 1; label <= colors.table.class_count(); ++label) {
      pixels[colors.table.classes()[label - 1]] = cv::countNonZero(r.labels == label);
      accepted_pixels[colors.table.classes()[label - 1]] = cv::countNonZero(r.accepted == label);
    }
    files.push_back({{"image", args.images[i]},
                     {"stem", stem},
                     {"size_px", {images[i].cols, images[i].rows}},
                     {"positions", r.geometry},
                     {"class_pixels", pixels},
                     {"accepted_pixels", accepted_pixels},
                     {"targets", targets}});
  }
  const Json summary = {{"format", "rovio-targets"},
                        {"version", 1},
                        {"params", args.params},
                        {"head", HeadName(head)},
                        {"frame", "robot: x forward, y left, z up, metres, origin on the floor at the rotation centre"},
                        {"images", files}};
  WriteJsonAtomic((out / "targets.json").string(), summary);
  stage.Publish();
  std::cout << "rovio classify: " << images.size() << " images, " << found << " targets (" << located
            << " located), " << rejected << " blobs rejected by their shape, in " << args.out << "\n";
}

}  // namespace

void RegisterClassifyCommand(CLI::App& app) {
  auto args = std::make_shared<ClassifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "classify",
      "Classify images of any size with the parameter file's colour table and find the targets: per image "
      "DIR/<stem>.<class>.png (pixels of the targets whose shape passed), DIR/<stem>.<class>.colour.png (the colour "
      "table's raw mask), DIR/<stem>.overlay.png, and DIR/targets.json with every blob, accepted or rejected with the "
      "reason, and the positions (only for images of the parameter file's size) (docs/colors.md).");
  cmd->add_option("--params", args->params, "Parameter file with a \"colors\" section (rovio train-colors)")
      ->required();
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_option("--head", args->head, "Head position the images were taken with")
      ->check(CLI::IsMember({"down", "up"}))
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->add_option("IMAGE", args->images,
                  "Images (PNG or JPEG), of any size; positions only at the parameter file's size")
      ->required();
  cmd->callback([args]() { Run(*args); });
}

}  // namespace rovio
