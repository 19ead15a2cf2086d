#include "core/color_table.h"

#include <array>
#include <cstdio>
#include <stdexcept>

#include "core/error.h"

namespace rovio {
namespace {

constexpr char kFormat[] = "rovio-colors";
constexpr char kEncoding[] = "xor-rle-base64";
constexpr char kBase64Alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// A cell's predecessor for the XOR step: one green step back (same red, so a
// smooth class region gives zeros); the first green line XORs with nothing.
size_t XorStride(int bits) { return size_t{1} << bits; }

void AppendVarint(std::string& out, size_t value) {
  while (value >= 0x80) {
    out.push_back(static_cast<char>((value & 0x7f) | 0x80));
    value >>= 7;
  }
  out.push_back(static_cast<char>(value));
}

std::string Hex32(uint32_t value) {
  char text[9];
  std::snprintf(text, sizeof text, "%08x", value);
  return text;
}

TargetClassParams TargetParamsFromJson(const JsonFields& f, const std::string& class_name) {
  f.RejectUnknownKeys({"kind", "footprint", "footprint_m", "center_height_m", "min_area_px", "shape"});
  TargetClassParams p = DefaultTargetParams(class_name);
  if (f.Has("kind")) {
    const TargetKind kind = f.Choice("kind", {"floor", "face"}) == "face" ? TargetKind::kFace : TargetKind::kFloor;
    // Another kind than the class's default starts from that kind's defaults.
    if (kind != p.kind) {
      TargetClassParams fresh;  // no shape rule either: the class's is for its default kind
      fresh.kind = kind;
      fresh.min_area_px = p.min_area_px;
      p = fresh;
    }
  }
  if (f.Has("footprint")) {
    const std::string name = f.Choice("footprint", {"point", "circle", "square"});
    const Footprint footprint = name == "circle"   ? Footprint::kCircle
                                : name == "square" ? Footprint::kSquare
                                                   : Footprint::kPoint;
    if (footprint != p.footprint) p.footprint_m = 0.0;  // a size given for another shape does not carry over
    p.footprint = footprint;
  }
  if (p.kind == TargetKind::kFace && p.footprint != Footprint::kPoint) {
    f.Fail("footprint", "a face target has no footprint (it is located from the base of its face)");
  }
  if (p.footprint == Footprint::kPoint) {
    if (f.Has("footprint_m")) f.Fail("footprint_m", "only a circle or square footprint has a size");
  } else if (f.Has("footprint_m") || p.footprint_m <= 0.0) {
    p.footprint_m = f.Number("footprint_m", 0.001, 10.0);
  }
  if (f.Has("center_height_m")) {
    if (p.kind != TargetKind::kFace) f.Fail("center_height_m", "only a face target has a centre height");
    p.center_height_m = f.Number("center_height_m", 0.0, 10.0);
  }
  p.min_area_px = f.IntegerOr("min_area_px", p.min_area_px, 1, 1000000);
  if (const auto shape = f.OptionalObject("shape")) p.shape = ShapeRulesFromJson(*shape, p.shape);
  return p;
}

Json TargetParamsToJson(const TargetClassParams& p) {
  Json json = {{"kind", TargetKindName(p.kind)}, {"min_area_px", p.min_area_px}};
  if (p.kind == TargetKind::kFloor) {
    json["footprint"] = FootprintName(p.footprint);
    if (p.footprint != Footprint::kPoint) json["footprint_m"] = p.footprint_m;
  }
  if (p.center_height_m) json["center_height_m"] = *p.center_height_m;
  json["shape"] = ShapeRulesToJson(p.shape);
  return json;
}

}  // namespace

ColorTable::ColorTable(std::vector<std::string> classes, int bits, std::vector<uint8_t> labels)
    : classes_(std::move(classes)), bits_(bits), labels_(std::move(labels)) {
  if (bits_ < kMinTableBits || bits_ > kMaxTableBits) throw std::invalid_argument("ColorTable: bits out of range");
  if (classes_.empty() || classes_.size() > 254) throw std::invalid_argument("ColorTable: 1 to 254 classes");
  if (labels_.size() != CellCount(bits_)) throw std::invalid_argument("ColorTable: wrong number of cells");
  for (uint8_t label : labels_) {
    if (label > classes_.size()) throw std::invalid_argument("ColorTable: label beyond the classes");
  }
  const int shift = 8 - bits_;
  offset_r_.resize(256);
  offset_g_.resize(256);
  offset_b_.resize(256);
  for (int v = 0; v < 256; ++v) {
    offset_r_[v] = static_cast<uint32_t>(v >> shift) << (2 * bits_);
    offset_g_[v] = static_cast<uint32_t>(v >> shift) << bits_;
    offset_b_[v] = static_cast<uint32_t>(v >> shift);
  }
}

int ColorTable::LabelOf(const std::string& class_name) const {
  for (size_t i = 0; i < classes_.size(); ++i) {
    if (classes_[i] == class_name) return static_cast<int>(i) + 1;
  }
  return 0;
}

size_t ColorTable::CellOf(int r, int g, int b, int bits) {
  const int shift = 8 - bits;
  return (static_cast<size_t>(r >> shift) << (2 * bits)) | (static_cast<size_t>(g >> shift) << bits) |
         static_cast<size_t>(b >> shift);
}

cv::Vec3d ColorTable::CellCentre(size_t cell, int bits) {
  const size_t mask = (size_t{1} << bits) - 1;
  const int shift = 8 - bits;
  const double half = ((1 << shift) - 1) / 2.0;
  return {static_cast<double>((cell >> (2 * bits)) << shift) + half,
          static_cast<double>(((cell >> bits) & mask) << shift) + half,
          static_cast<double>((cell & mask) << shift) + half};
}

cv::Mat ColorTable::Classify(const cv::Mat& bgr) const {
  cv::Mat labels;
  Classify(bgr, labels);
  return labels;
}

void ColorTable::Classify(const cv::Mat& bgr, cv::Mat& labels) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("", "image", "expected a non-empty 8-bit BGR image");
  if (labels_.empty()) throw std::logic_error("ColorTable::Classify on an empty table");
  labels.create(bgr.size(), CV_8UC1);
  const uint8_t* table = labels_.data();
  const uint32_t* off_r = offset_r_.data();
  const uint32_t* off_g = offset_g_.data();
  const uint32_t* off_b = offset_b_.data();
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* in = bgr.ptr<uint8_t>(y);
    uint8_t* out = labels.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, in += 3) out[x] = table[off_b[in[0]] | off_g[in[1]] | off_r[in[2]]];
  }
}

cv::Mat LabelMask(const cv::Mat& labels, int label) {
  cv::Mat mask;
  cv::compare(labels, cv::Scalar(label), mask, cv::CMP_EQ);
  return mask;
}

const char* TargetKindName(TargetKind kind) { return kind == TargetKind::kFace ? "face" : "floor"; }

const char* FootprintName(Footprint footprint) {
  switch (footprint) {
    case Footprint::kCircle:
      return "circle";
    case Footprint::kSquare:
      return "square";
    case Footprint::kPoint:
      break;
  }
  return "point";
}

TargetClassParams DefaultTargetParams(const std::string& class_name) {
  TargetClassParams p;
  if (class_name == "cone") {
    p.kind = TargetKind::kFloor;
    p.footprint = Footprint::kSquare;
    p.footprint_m = 0.207;
    p.min_area_px = 30;
  } else if (class_name == "tag") {
    p.kind = TargetKind::kFace;
    p.min_area_px = 20;
  }
  p.shape = DefaultShapeRules(class_name);
  return p;
}

const TargetClassParams& ColorsSection::TargetParams(const std::string& class_name) const {
  static const TargetClassParams kDefault;
  const auto it = targets.find(class_name);
  return it != targets.end() ? it->second : kDefault;
}

// ---------------------------------------------------------------------------
// Storage.

uint32_t Crc32(const uint8_t* data, size_t size) {
  static const std::array<uint32_t, 256> kTable = [] {
    std::array<uint32_t, 256> table{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      table[i] = c;
    }
    return table;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) crc = kTable[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

std::string Base64Encode(const std::string& bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kBase64Alphabet[(v >> (6 * k)) & 63]);
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint8_t(bytes[i]) << 16;
    out += {kBase64Alphabet[(v >> 18) & 63], kBase64Alphabet[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8);
    out += {kBase64Alphabet[(v >> 18) & 63], kBase64Alphabet[(v >> 12) & 63], kBase64Alphabet[(v >> 6) & 63], '='};
  }
  return out;
}

std::optional<std::string> Base64Decode(const std::string& text) {
  static const std::array<int, 256> kValue = [] {
    std::array<int, 256> value{};
    value.fill(-1);
    for (int i = 0; i < 64; ++i) value[static_cast<uint8_t>(kBase64Alphabet[i])] = i;
    return value;
  }();
  if (text.size() % 4 != 0) return std::nullopt;
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    int v[4];
    int padding = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = text[i + k];
      if (c == '=' && last && k >= 2) {
        v[k] = 0;
        ++padding;
        continue;
      }
      if (padding > 0) return std::nullopt;  // data after padding
      v[k] = kValue[static_cast<uint8_t>(c)];
      if (v[k] < 0) return std::nullopt;
    }
    const uint32_t word = (v[0] << 18) | (v[1] << 12) | (v[2] << 6) | v[3];
    out.push_back(static_cast<char>(word >> 16));
    if (padding < 2) out.push_back(static_cast<char>((word >> 8) & 0xff));
    if (padding < 1) out.push_back(static_cast<char>(word & 0xff));
  }
  return out;
}

std::string EncodeTableLabels(const std::vector<uint8_t>& labels, int bits) {
  const size_t stride = XorStride(bits);
  std::string runs;
  size_t i = 0;
  while (i < labels.size()) {
    auto delta = [&](size_t k) {
      return static_cast<uint8_t>(k >= stride ? labels[k] ^ labels[k - stride] : labels[k]);
    };
    const uint8_t value = delta(i);
    size_t run = 1;
    while (i + run < labels.size() && delta(i + run) == value) ++run;
    runs.push_back(static_cast<char>(value));
    AppendVarint(runs, run);
    i += run;
  }
  return Base64Encode(runs);
}

std::vector<uint8_t> DecodeTableLabels(const std::string& data, int bits, int max_label, const std::string& file,
                                       const std::string& field) {
  const std::optional<std::string> runs = Base64Decode(data);
  if (!runs) throw InputError(file, field, "corrupt colour table: not valid base64");
  const size_t cells = ColorTable::CellCount(bits);
  const size_t stride = XorStride(bits);
  std::vector<uint8_t> labels;
  labels.reserve(cells);
  size_t p = 0;
  while (p < runs->size()) {
    const uint8_t value = static_cast<uint8_t>((*runs)[p++]);
    size_t run = 0;
    int shift = 0;
    while (true) {
      if (p >= runs->size() || shift > 35) throw InputError(file, field, "corrupt colour table: truncated run");
      const uint8_t byte = static_cast<uint8_t>((*runs)[p++]);
      run |= static_cast<size_t>(byte & 0x7f) << shift;
      shift += 7;
      if (!(byte & 0x80)) break;
    }
    if (run == 0 || run > cells - labels.size()) {
      throw InputError(file, field,
                       "corrupt colour table: the runs do not add up to " + std::to_string(cells) + " cells");
    }
    for (size_t k = 0; k < run; ++k) {
      const size_t i = labels.size();
      const uint8_t label = i >= stride ? static_cast<uint8_t>(value ^ labels[i - stride]) : value;
      if (label > max_label) {
        throw InputError(file, field,
                         "corrupt colour table: label " + std::to_string(label) + " in cell " + std::to_string(i) +
                             " but only " + std::to_string(max_label) + " classes");
      }
      labels.push_back(label);
    }
  }
  if (labels.size() != cells) {
    throw InputError(
        file, field,
        "corrupt colour table: " + std::to_string(labels.size()) + " cells instead of " + std::to_string(cells));
  }
  return labels;
}

// ---------------------------------------------------------------------------
// JSON.

ColorsSection ColorsSectionFromJson(const Json& json, const std::string& file) {
  const JsonFields f(json, file, "colors");
  f.RejectUnknownKeys({"format", "version", "classes", "bits_per_channel", "table", "targets", "training"});
  if (f.String("format") != kFormat) f.Fail("format", "expected \"" + std::string(kFormat) + "\"");
  const int version = f.Integer("version");
  if (version != kColorsVersion) f.Fail("version", "unsupported version " + std::to_string(version) + " (expected 1)");

  const Json& classes_json = f.Raw("classes");
  if (!classes_json.is_array() || classes_json.empty() || classes_json.size() > 254) {
    f.Fail("classes", "expected an array of 1 to 254 class names");
  }
  std::vector<std::string> classes;
  for (size_t i = 0; i < classes_json.size(); ++i) {
    const std::string field = "classes[" + std::to_string(i) + "]";
    if (!classes_json[i].is_string() || classes_json[i].get<std::string>().empty()) {
      f.Fail(field, "expected a non-empty string");
    }
    const std::string name = classes_json[i].get<std::string>();
    if (name == "background" || name == "ignore") f.Fail(field, "\"" + name + "\" is reserved");
    for (const std::string& c : classes) {
      if (c == name) f.Fail(field, "class \"" + name + "\" appears twice");
    }
    classes.push_back(name);
  }
  const int bits = f.Integer("bits_per_channel", kMinTableBits, kMaxTableBits);

  const JsonFields table = f.Object("table");
  table.RejectUnknownKeys({"encoding", "crc32", "data"});
  if (table.String("encoding") != kEncoding) {
    table.Fail("encoding", "unknown encoding (expected \"" + std::string(kEncoding) + "\")");
  }
  const std::string crc_text = table.String("crc32");
  std::vector<uint8_t> labels =
      DecodeTableLabels(table.String("data"), bits, static_cast<int>(classes.size()), file, table.PathOf("data"));
  const std::string crc = Hex32(Crc32(labels.data(), labels.size()));
  if (crc != crc_text) {
    table.Fail("data", "corrupt colour table: CRC-32 of the cells is " + crc + ", the file says " + crc_text);
  }

  ColorsSection section;
  section.table = ColorTable(classes, bits, std::move(labels));
  if (const auto targets = f.OptionalObject("targets")) {
    std::set<std::string> known(classes.begin(), classes.end());
    targets->RejectUnknownKeys(known);
    for (const std::string& c : classes) {
      if (targets->Has(c)) section.targets[c] = TargetParamsFromJson(targets->Object(c), c);
    }
  }
  if (f.Has("training")) section.training = f.Raw("training");
  return section;
}

Json ColorsSectionToJson(const ColorsSection& section) {
  const ColorTable& t = section.table;
  Json json = {{"format", kFormat},
               {"version", kColorsVersion},
               {"classes", t.classes()},
               {"bits_per_channel", t.bits()},
               {"table",
                {{"encoding", kEncoding},
                 {"crc32", Hex32(Crc32(t.labels().data(), t.labels().size()))},
                 {"data", EncodeTableLabels(t.labels(), t.bits())}}}};
  Json targets = Json::object();
  for (const auto& [name, params] : section.targets) targets[name] = TargetParamsToJson(params);
  json["targets"] = targets;
  if (!section.training.is_null()) json["training"] = section.training;
  return json;
}

ColorsSection LoadColorsSection(const RobotParams& params, const std::string& file) {
  if (!params.sections.contains("colors") || params.sections["colors"].is_null()) {
    throw InputError(file, "colors",
                     "missing: the parameter file has no colour table (make one with rovio train-colors)");
  }
  return ColorsSectionFromJson(params.sections["colors"], file);
}

}  // namespace rovio
