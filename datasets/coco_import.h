#pragma once

// COCO instance annotations (one JSON for many images, as CVAT and most
// labelling tools export): "images" (id, file_name, width, height),
// "annotations" (image_id, category_id, segmentation as polygons
// [[x1, y1, x2, y2, ...], ...] or RLE {"counts", "size": [h, w]}) and
// "categories" (id, name). docs/dataset.md, "Importing".

#include <string>
#include <vector>

#include "core/json_fields.h"
#include "datasets/label_regions.h"

namespace rovio {

// True when `json` looks like a COCO file (an object with "images" and "annotations").
bool IsCocoJson(const Json& json);

// The labels of every image of the file, in "images" order. InputError naming
// the file and the field ("annotations[4].segmentation") for a malformed file.
std::vector<ImageLabels> ParseCoco(const Json& json, const std::string& file);

}  // namespace rovio
