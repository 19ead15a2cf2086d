#include "datasets/color_import.h"

#include <algorithm>
#include <filesystem>
#include <numeric>

#include "core/dataset.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "datasets/coco_import.h"
#include "datasets/dataset_output.h"
#include "datasets/labelme_import.h"
#include "datasets/mask_folder_import.h"
#include "datasets/photo_io.h"

namespace rovio {
namespace {

namespace fs = std::filesystem;

constexpr const char* kIgnoreClass = "ignore";  // unsure pixels (classify/pixel_samples.h)

struct LabelSource {
  std::string format;
  std::vector<ImageLabels> images;
  std::map<std::string, size_t> by_name;  // image file name or stem -> images index
  std::map<std::string, int> skipped_shapes;
  std::vector<std::string> thresholded;
};

void Say(const std::function<void(const std::string&)>& sink, const std::string& line) {
  if (sink) sink(line);
}

void Index(LabelSource& source, const std::string& name, size_t index) {
  if (!name.empty()) source.by_name.emplace(name, index);
}

void AddImage(LabelSource& source, ImageLabels labels, const std::string& extra_name = "") {
  const size_t index = source.images.size();
  Index(source, labels.image, index);
  Index(source, fs::path(labels.image).stem().string(), index);
  Index(source, extra_name, index);
  source.images.push_back(std::move(labels));
}

std::vector<fs::path> JsonFiles(const std::string& dir) {
  std::vector<fs::path> files;
  std::error_code error;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, error)) {
    if (e.is_regular_file() && LowerExtension(e.path().string()) == ".json") files.push_back(e.path());
  }
  if (error) throw InputError(dir, "", "cannot list the folder: " + error.message());
  std::sort(files.begin(), files.end());
  return files;
}

void AddCoco(LabelSource& source, const Json& json, const std::string& file) {
  source.format = "coco";
  for (ImageLabels& labels : ParseCoco(json, file)) AddImage(source, std::move(labels));
}

void AddLabelme(LabelSource& source, const Json& json, const std::string& file) {
  source.format = "labelme";
  ImageLabels labels = ParseLabelme(json, file, &source.skipped_shapes);
  const std::string stem = fs::path(file).stem().string();
  if (labels.image.empty()) labels.image = stem;
  AddImage(source, std::move(labels), stem);
}

LabelSource LoadLabelFolder(const std::string& dir, const std::function<void(const std::string&)>& warn) {
  LabelSource source;
  const std::vector<fs::path> files = JsonFiles(dir);
  if (files.empty()) {
    if (!LooksLikeMaskFolder(dir)) {
      throw InputError(dir, "--labels", "no LabelMe or COCO .json file and no <stem>.<class>.png mask in the folder");
    }
    MaskFolder masks = ReadMaskFolder(dir);
    source.format = "masks";
    source.thresholded = std::move(masks.thresholded);
    for (ImageLabels& labels : masks.images) AddImage(source, std::move(labels));
    return source;
  }
  std::vector<std::string> other;
  for (const fs::path& file : files) {
    const Json json = ReadJsonFile(file.string());
    if (IsCocoJson(json)) {
      if (!source.images.empty()) {
        throw InputError(file.string(), "--labels", "a COCO file beside other label files: give it with --labels FILE");
      }
      AddCoco(source, json, file.string());
      if (files.size() > 1)
        throw InputError(dir, "--labels", "a COCO file beside other .json files: give it with --labels FILE");
    } else if (IsLabelmeJson(json)) {
      AddLabelme(source, json, file.string());
    } else {
      other.push_back(file.filename().string());
    }
  }
  if (!other.empty())
    Say(warn, "note: " + std::to_string(other.size()) + " .json files are not LabelMe files, skipped (" +
                  other.front() + (other.size() > 1 ? ", ..." : "") + ")");
  return source;
}

LabelSource LoadLabelSource(const std::string& path, const std::function<void(const std::string&)>& warn) {
  std::error_code error;
  if (fs::is_directory(path, error)) return LoadLabelFolder(path, warn);
  if (!fs::exists(path, error)) throw InputError(path, "--labels", "no such file or folder");
  LabelSource source;
  const Json json = ReadJsonFile(path);
  if (IsCocoJson(json)) {
    AddCoco(source, json, path);
  } else if (IsLabelmeJson(json)) {
    AddLabelme(source, json, path);
  } else {
    throw InputError(path, "",
                     "neither a LabelMe file (no \"shapes\") nor a COCO file (no \"images\" and \"annotations\")");
  }
  return source;
}

const ImageLabels* FindLabels(const LabelSource& source, const std::string& image_path) {
  for (const std::string& key : {fs::path(image_path).filename().string(), fs::path(image_path).stem().string()}) {
    const auto it = source.by_name.find(key);
    if (it != source.by_name.end()) return &source.images[it->second];
  }
  return nullptr;
}

std::vector<std::string> LabelsOf(const ImageLabels& labels) {
  std::vector<std::string> names;
  for (const LabelledPolygon& p : labels.polygons) names.push_back(p.label);
  for (const LabelledRaster& r : labels.rasters) names.push_back(r.label);
  return names;
}

// The classes to write: --classes in its order, else every label met, sorted; "ignore" is never a class.
std::vector<std::string> ChooseClasses(const ColorImportOptions& options,
                                       const std::vector<const ImageLabels*>& matched,
                                       std::map<std::string, int>* unknown) {
  std::vector<std::string> classes;
  for (const std::string& c : options.classes) {
    if (c.empty() || SafeFileName(c) != c) {
      throw InputError("", "--classes", "\"" + c + "\" is not a class name (letters, digits, '.', '_', '-')");
    }
    if (c == kIgnoreClass) throw InputError("", "--classes", "\"ignore\" marks unsure pixels, it is not a class");
    if (std::find(classes.begin(), classes.end(), c) == classes.end()) classes.push_back(c);
  }
  std::set<std::string> seen;
  for (const ImageLabels* labels : matched) {
    if (!labels) continue;
    for (const std::string& label : LabelsOf(*labels)) {
      if (label == kIgnoreClass) continue;
      if (!options.classes.empty()) {
        if (std::find(classes.begin(), classes.end(), label) == classes.end()) ++(*unknown)[label];
        continue;
      }
      if (SafeFileName(label) != label) {
        throw InputError(labels->origin, "label",
                         "\"" + label +
                             "\" cannot be a class name (letters, digits, '.', '_', '-'); "
                             "choose the classes with --classes");
      }
      seen.insert(label);
    }
  }
  if (options.classes.empty()) classes.assign(seen.begin(), seen.end());
  if (classes.empty()) throw InputError(options.labels, "--labels", "no labelled region for any of the images");
  return classes;
}

std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

void CheckLabelSize(const ImageLabels& labels, const Photo& photo, const std::string& image_path) {
  const int w = photo.bgr.cols, h = photo.bgr.rows;
  if (labels.width > 0 && (labels.width != w || labels.height != h)) {
    const bool swapped = labels.width == h && labels.height == w;
    throw InputError(labels.origin, "imageWidth",
                     "the labels were drawn on a " + SizeText(labels.width, labels.height) + " image but " +
                         image_path + " is " + SizeText(w, h) +
                         (swapped ? " (turned by its EXIF orientation " + std::to_string(photo.orientation) +
                                        "? the labelling tool must show the image upright)"
                                  : ""));
  }
  for (const LabelledRaster& r : labels.rasters) {
    if (r.mask.cols != w || r.mask.rows != h) {
      throw InputError(
          r.origin, "",
          "mask is " + SizeText(r.mask.cols, r.mask.rows) + " but its image " + image_path + " is " + SizeText(w, h));
    }
  }
}

// One 0/255 mask per class (and "ignore" when labelled) of one image.
std::map<std::string, cv::Mat> RasteriseLabels(const ImageLabels* labels, const std::vector<std::string>& classes,
                                               cv::Size size) {
  std::map<std::string, cv::Mat> masks;
  for (const std::string& c : classes) masks[c] = cv::Mat::zeros(size, CV_8UC1);
  if (!labels) return masks;
  auto target = [&](const std::string& label) -> cv::Mat* {
    if (label == kIgnoreClass && !masks.count(label)) masks[label] = cv::Mat::zeros(size, CV_8UC1);
    const auto it = masks.find(label);
    return it == masks.end() ? nullptr : &it->second;
  };
  for (const LabelledPolygon& p : labels->polygons) {
    if (cv::Mat* mask = target(p.label)) {
      cv::Mat part = cv::Mat::zeros(size, CV_8UC1);
      FillPolygonByCentres(part, p.points);
      *mask |= part;
    }
  }
  for (const LabelledRaster& r : labels->rasters) {
    if (cv::Mat* mask = target(r.label)) *mask |= (r.mask != 0);
  }
  return masks;
}

struct ImportedImage {
  Frame frame;
  std::set<std::string> present;
};

ImportedImage ImportImage(const std::string& path, const std::string& id, const ImageLabels* labels,
                          const std::vector<std::string>& classes, const std::string& out_dir,
                          const ColorImportOptions& options) {
  const Photo photo = ReadPhoto(path);
  if (!photo.note.empty()) Say(options.warn, "note: " + path + ": " + photo.note);
  if (labels) CheckLabelSize(*labels, photo, path);
  ImportedImage out;
  out.frame.id = id;
  out.frame.set = "colors";
  out.frame.image = StorePhoto(path, photo, out_dir, "images/" + id);
  for (const auto& [name, mask] : RasteriseLabels(labels, classes, photo.bgr.size())) {
    out.frame.masks[name] = "masks/" + id + "." + name + ".png";
    WriteImageFile((fs::path(out_dir) / out.frame.masks[name]).string(), mask);
    if (name != kIgnoreClass && cv::countNonZero(mask) > 0) out.present.insert(name);
  }
  return out;
}

std::string CountList(const std::map<std::string, int>& counts, const std::string& unit) {
  std::string text;
  for (const auto& [name, n] : counts) {
    text += (text.empty() ? "" : ", ") + name + " (" + std::to_string(n) + " " + unit + (n == 1 ? "" : "s") + ")";
  }
  return text;
}

void WarnAboutSource(const LabelSource& source, const std::vector<const ImageLabels*>& matched,
                     const std::map<std::string, int>& unknown, const ColorImportOptions& options) {
  if (!source.skipped_shapes.empty()) {
    Say(options.warn,
        "warning: skipped LabelMe shapes that enclose no area: " + CountList(source.skipped_shapes, "shape"));
  }
  if (!unknown.empty()) Say(options.warn, "warning: labels not in --classes, ignored: " + CountList(unknown, "region"));
  if (!source.thresholded.empty()) {
    Say(options.warn, "warning: " + std::to_string(source.thresholded.size()) +
                          " masks were JPEG or had grey values and were thresholded at 128 (" +
                          source.thresholded.front() + (source.thresholded.size() > 1 ? ", ..." : "") +
                          "); save masks as 0/255 PNG");
  }
  const int unlabelled = static_cast<int>(std::count(matched.begin(), matched.end(), nullptr));
  if (unlabelled > 0) {
    Say(options.warn, "warning: " + std::to_string(unlabelled) + " images have no labels in " + options.labels +
                          " and are imported as all background");
  }
  std::set<const ImageLabels*> used(matched.begin(), matched.end());
  const size_t unused = source.images.size() - (used.size() - used.count(nullptr));
  if (unused > 0) {
    Say(options.warn, "note: " + std::to_string(unused) + " labelled images of " + options.labels +
                          " are not among the images given, skipped");
  }
}

}  // namespace

std::vector<bool> HoldOutEveryFifth(const std::vector<std::string>& ids,
                                    const std::vector<std::set<std::string>>& classes_present) {
  std::vector<size_t> order(ids.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (classes_present[a] != classes_present[b]) return classes_present[a] > classes_present[b];
    return ids[a] < ids[b];
  });
  std::vector<bool> test(ids.size(), false);
  for (size_t k = 4; k < order.size(); k += 5) test[order[k]] = true;
  // Every class keeps a training image.
  std::map<std::string, int> train_count;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!test[i])
      for (const std::string& c : classes_present[i]) ++train_count[c];
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    if (!test[i]) continue;
    for (const std::string& c : classes_present[i]) {
      if (train_count[c] == 0) test[i] = false;
    }
    if (!test[i])
      for (const std::string& c : classes_present[i]) ++train_count[c];
  }
  return test;
}

ColorImportSummary ImportColors(const ColorImportOptions& options) {
  if (options.images.empty()) throw InputError("", "IMAGES", "no image given");
  if (options.split != "auto" && options.split != "none") {
    throw InputError("", "--split", "expected auto or none, got \"" + options.split + "\"");
  }
  const LabelSource source = LoadLabelSource(options.labels, options.warn);
  std::vector<const ImageLabels*> matched;
  std::map<std::string, std::string> ids;  // id -> image path
  for (const std::string& path : options.images) {
    const std::string id = SafeFileName(fs::path(path).stem().string());
    const auto [it, fresh] = ids.emplace(id, path);
    if (!fresh) throw InputError(path, "", "two images are named \"" + id + "\" (also " + it->second + ")");
    matched.push_back(FindLabels(source, path));
  }
  std::map<std::string, int> unknown;
  const std::vector<std::string> classes = ChooseClasses(options, matched, &unknown);
  WarnAboutSource(source, matched, unknown, options);

  StagedFolder out(options.out, options.force);
  for (const char* sub : {"images", "masks"}) fs::create_directories(fs::path(out.dir()) / sub);
  Dataset dataset;
  dataset.dir = out.dir();
  dataset.name = fs::path(options.out).lexically_normal().filename().string();
  if (dataset.name.empty()) dataset.name = "imported";
  std::vector<std::string> frame_ids;
  std::vector<std::set<std::string>> present;
  ColorImportSummary summary;
  summary.format = source.format;
  summary.classes = classes;
  for (size_t i = 0; i < options.images.size(); ++i) {
    const std::string id = SafeFileName(fs::path(options.images[i]).stem().string());
    ImportedImage image = ImportImage(options.images[i], id, matched[i], classes, out.dir(), options);
    for (const std::string& c : image.present) ++summary.frames_with_class[c];
    frame_ids.push_back(id);
    present.push_back(image.present);
    dataset.frames.push_back(std::move(image.frame));
    if ((i + 1) % 10 == 0 || i + 1 == options.images.size()) {
      Say(options.progress,
          "import-colors: " + std::to_string(i + 1) + "/" + std::to_string(options.images.size()) + " images");
    }
  }
  if (options.split == "auto") {
    const std::vector<bool> test = HoldOutEveryFifth(frame_ids, present);
    for (size_t i = 0; i < test.size(); ++i) dataset.frames[i].split = test[i] ? "test" : "train";
  }
  for (const Frame& f : dataset.frames) (f.split && *f.split == "test" ? summary.test : summary.train)++;
  summary.images = static_cast<int>(dataset.frames.size());
  SaveManifest(dataset);
  out.Publish();
  return summary;
}

}  // namespace rovio
