#pragma once

// LabelMe annotation files (one JSON per image): "shapes", each with a
// "label", "points" ([[x, y], ...]) and a "shape_type" (polygon, rectangle,
// circle; others are skipped and counted), and "imagePath", "imageWidth",
// "imageHeight". docs/dataset.md, "Importing".

#include <map>
#include <string>

#include "core/json_fields.h"
#include "datasets/label_regions.h"

namespace rovio {

// True when `json` looks like a LabelMe file (an object with "shapes").
bool IsLabelmeJson(const Json& json);

// The labels of one LabelMe file. `skipped` counts the shapes of other types
// by type. InputError naming the file and the field ("shapes[2].points") for
// a malformed file.
ImageLabels ParseLabelme(const Json& json, const std::string& file, std::map<std::string, int>* skipped);

}  // namespace rovio
