#pragma once

// `rovio dataset import-colors`: photographs and their labels (LabelMe files,
// a COCO file, or a folder of mask images) into a dataset's "colors" frames:
// the images, one 0/255 PNG mask per image and class, and manifest.json
// (docs/dataset.md, "Importing").

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace rovio {

struct ColorImportOptions {
  std::vector<std::string> images;
  std::string labels;                                // a LabelMe or COCO file, or a folder of LabelMe files or masks
  std::string out;                                   // the dataset folder
  std::string split = "auto";                        // auto: every fifth image held out (HoldOutEveryFifth); none
  std::vector<std::string> classes;                  // the classes to keep, in this order; empty: every label
  bool force = false;                                // replace a non-empty --out
  std::function<void(const std::string&)> progress;  // progress lines; may be empty
  std::function<void(const std::string&)> warn;      // notes and warnings, one line each; may be empty
};

struct ColorImportSummary {
  std::string format;  // labelme | coco | masks
  int images = 0;
  int train = 0;
  int test = 0;
  std::vector<std::string> classes;
  std::map<std::string, int> frames_with_class;
};

// Writes the dataset (all of it or, on InputError, nothing).
ColorImportSummary ImportColors(const ColorImportOptions& options);

// The held-out images of `--split auto`: the images grouped by which classes
// they show, each group in id order, the groups one after the other (by their
// class sets), and every fifth image of that sequence held out; so each group
// gives one image in five (within one), and the split depends on the ids and
// the labels only. An image is kept for training when holding it out would
// leave one of its classes without a training image. Returns true = test.
std::vector<bool> HoldOutEveryFifth(const std::vector<std::string>& ids,
                                    const std::vector<std::set<std::string>>& classes_present);

}  // namespace rovio
