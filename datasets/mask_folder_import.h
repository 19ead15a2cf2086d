#pragma once

// A folder of mask images, one per image and class: `<stem>.<class>.png`
// (0/255; 0/1 accepted), or `.jpg`/`.jpeg` (thresholded at 128: JPEG blurs
// the edges). docs/dataset.md, "Importing".

#include <string>
#include <vector>

#include "datasets/label_regions.h"

namespace rovio {

struct MaskFolder {
  std::vector<ImageLabels> images;       // one per stem, rasters labelled by class, sorted by stem
  std::vector<std::string> thresholded;  // mask files that were thresholded (JPEG, grey values)
};

// True when `dir` holds at least one `<stem>.<class>.<png|jpg|jpeg>` file.
bool LooksLikeMaskFolder(const std::string& dir);

// Every mask of the folder; InputError naming the file for an unreadable or
// colour mask.
MaskFolder ReadMaskFolder(const std::string& dir);

}  // namespace rovio
