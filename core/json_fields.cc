#include "core/json_fields.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/input_limits.h"

namespace rovio {

Json NumberOrNull(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }
namespace {

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string TypeName(const Json& value) { return value.type_name(); }

}  // namespace

Json ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file");
  // The size first (core/input_limits.h): a huge file is refused before it is read.
  std::error_code error;
  const uintmax_t size = std::filesystem::file_size(path, error);
  if (!error) CheckFileBytes(path, size, kMaxJsonBytes, "a JSON file");
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<size_t>(in.gcount()));
    CheckFileBytes(path, text.size(), kMaxJsonBytes, "a JSON file");  // a file growing, or not a regular one
  }
  return ParseJsonText(text, path);
}

Json ParseJsonText(const std::string& text, const std::string& origin) {
  ApplyImageLimitToOpenCv();  // every command reads JSON before any image: OpenCV gets the pixel limit early
  CheckFileBytes(origin, text.size(), kMaxJsonBytes, "JSON");
  // Depth and value count first, by a SAX pass that builds nothing (core/input_limits.h): the parser
  // itself is iterative, but copies and dumps of a deep value recurse. (nlohmann's parser callback
  // would do it in the same pass, but it scans the parent array after every object: quadratic.)
  struct Limits {
    const std::string& origin;
    int depth = 0;
    size_t values = 0;
    bool Value() {
      if (++values > kMaxJsonValues) {
        throw InputError(origin, "", "JSON holds more than " + std::to_string(kMaxJsonValues) +
                                         " values, the limit (core/input_limits.h)");
      }
      return true;
    }
    bool Open() {
      if (++depth > kMaxJsonDepth) {
        throw InputError(origin, "", "JSON nested more than " + std::to_string(kMaxJsonDepth) +
                                         " levels deep, the limit (core/input_limits.h)");
      }
      return Value();
    }
    bool null() { return Value(); }
    bool boolean(bool) { return Value(); }
    bool number_integer(Json::number_integer_t) { return Value(); }
    bool number_unsigned(Json::number_unsigned_t) { return Value(); }
    bool number_float(Json::number_float_t, const std::string&) { return Value(); }
    bool string(std::string&) { return Value(); }
    bool binary(Json::binary_t&) { return Value(); }
    bool start_object(size_t) { return Open(); }
    bool key(std::string&) { return true; }
    bool end_object() { return --depth, true; }
    bool start_array(size_t) { return Open(); }
    bool end_array() { return --depth, true; }
    bool parse_error(size_t, const std::string&, const nlohmann::detail::exception&) { return false; }
  } limits{origin};
  try {
    Json::sax_parse(text, &limits);  // a syntax error stops it; the parse below reports it
    return Json::parse(text);
  } catch (const Json::exception& e) {
    // Besides parse_error, nlohmann throws out_of_range.406 for a number that
    // overflows a double ("1e999"). Both are bad input.
    std::string what = e.what();
    // nlohmann prefixes "[json.exception.parse_error.101] "; keep the human part.
    const size_t bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    throw InputError(origin, "", "invalid JSON: " + what);
  }
}

JsonFields::JsonFields(const Json& object, std::string file, std::string path)
    : object_(object), file_(std::move(file)), path_(std::move(path)) {
  if (!object_.is_object()) {
    throw InputError(file_, path_.empty() ? "(top level)" : path_,
                     "expected an object, found " + TypeName(object_));
  }
}

std::string JsonFields::PathOf(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void JsonFields::Fail(const std::string& key, const std::string& problem) const {
  throw InputError(file_, PathOf(key), problem);
}

bool JsonFields::Has(const std::string& key) const {
  return object_.contains(key) && !object_.at(key).is_null();
}

const Json& JsonFields::Require(const std::string& key) const {
  if (!object_.contains(key)) Fail(key, "missing required field");
  return object_.at(key);
}

const Json& JsonFields::Raw(const std::string& key) const { return Require(key); }

double JsonFields::Number(const std::string& key, double min, double max) const {
  const Json& value = Require(key);
  if (!value.is_number()) Fail(key, "expected a number, found " + TypeName(value));
  const double number = value.get<double>();
  if (!std::isfinite(number)) Fail(key, "must be finite");
  if (number < min || number > max) {
    Fail(key, "value " + FormatNumber(number) + " is outside [" + FormatNumber(min) + ", " +
                  FormatNumber(max) + "]");
  }
  return number;
}

double JsonFields::NumberOr(const std::string& key, double fallback, double min,
                            double max) const {
  return Has(key) ? Number(key, min, max) : fallback;
}

int JsonFields::Integer(const std::string& key, int min, int max) const {
  const Json& value = Require(key);
  if (!value.is_number_integer()) Fail(key, "expected an integer, found " + TypeName(value));
  // Unsigned values above LLONG_MAX would wrap to negative numbers in get<long long>.
  if (value.is_number_unsigned()) {
    const unsigned long long number = value.get<unsigned long long>();
    if (max < 0 || number > static_cast<unsigned long long>(max)) {
      Fail(key, "value " + std::to_string(number) + " is outside [" + std::to_string(min) + ", " +
                    std::to_string(max) + "]");
    }
  }
  const long long number = value.get<long long>();
  if (number < min || number > max) {
    Fail(key, "value " + std::to_string(number) + " is outside [" + std::to_string(min) + ", " +
                  std::to_string(max) + "]");
  }
  return static_cast<int>(number);
}

int JsonFields::IntegerOr(const std::string& key, int fallback, int min, int max) const {
  return Has(key) ? Integer(key, min, max) : fallback;
}

bool JsonFields::BoolOr(const std::string& key, bool fallback) const {
  if (!Has(key)) return fallback;
  const Json& value = object_.at(key);
  if (!value.is_boolean()) Fail(key, "expected true or false, found " + TypeName(value));
  return value.get<bool>();
}

std::string JsonFields::String(const std::string& key) const {
  const Json& value = Require(key);
  if (!value.is_string()) Fail(key, "expected a string, found " + TypeName(value));
  return value.get<std::string>();
}

std::string JsonFields::StringOr(const std::string& key, const std::string& fallback) const {
  return Has(key) ? String(key) : fallback;
}

std::string JsonFields::Choice(const std::string& key,
                               const std::set<std::string>& allowed) const {
  const std::string value = String(key);
  if (!allowed.count(value)) {
    std::string list;
    for (const std::string& a : allowed) list += (list.empty() ? "" : "|") + a;
    Fail(key, "unknown value \"" + value + "\" (expected " + list + ")");
  }
  return value;
}

std::string JsonFields::ChoiceOr(const std::string& key, const std::set<std::string>& allowed,
                                 const std::string& fallback) const {
  return Has(key) ? Choice(key, allowed) : fallback;
}

std::vector<double> JsonFields::NumberList(const std::string& key, size_t min_count,
                                           size_t max_count) const {
  const Json& value = Require(key);
  if (!value.is_array()) Fail(key, "expected an array of numbers, found " + TypeName(value));
  if (value.size() < min_count || value.size() > max_count) {
    Fail(key, "expected " +
                  (min_count == max_count ? std::to_string(min_count)
                                          : std::to_string(min_count) + " to " +
                                                std::to_string(max_count)) +
                  " numbers, found " + std::to_string(value.size()));
  }
  std::vector<double> numbers;
  numbers.reserve(value.size());
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string element = key + "[" + std::to_string(i) + "]";
    if (!value[i].is_number()) Fail(element, "expected a number, found " + TypeName(value[i]));
    const double number = value[i].get<double>();
    if (!std::isfinite(number)) Fail(element, "must be finite");
    numbers.push_back(number);
  }
  return numbers;
}

std::vector<double> JsonFields::Numbers(const std::string& key, size_t count, double min,
                                        double max) const {
  std::vector<double> numbers = NumberList(key, count, count);
  for (size_t i = 0; i < numbers.size(); ++i) {
    if (numbers[i] < min || numbers[i] > max) {
      Fail(key + "[" + std::to_string(i) + "]",
           "value " + FormatNumber(numbers[i]) + " is outside [" + FormatNumber(min) + ", " +
               FormatNumber(max) + "]");
    }
  }
  return numbers;
}

JsonFields JsonFields::Object(const std::string& key) const {
  const Json& value = Require(key);
  if (!value.is_object()) Fail(key, "expected an object, found " + TypeName(value));
  return JsonFields(value, file_, PathOf(key));
}

std::optional<JsonFields> JsonFields::OptionalObject(const std::string& key) const {
  if (!Has(key)) return std::nullopt;
  return Object(key);
}

std::vector<JsonFields> JsonFields::ObjectArray(const std::string& key) const {
  const Json& value = Require(key);
  if (!value.is_array()) Fail(key, "expected an array, found " + TypeName(value));
  std::vector<JsonFields> elements;
  elements.reserve(value.size());
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string element = PathOf(key) + "[" + std::to_string(i) + "]";
    if (!value[i].is_object()) {
      throw InputError(file_, element, "expected an object, found " + TypeName(value[i]));
    }
    elements.emplace_back(value[i], file_, element);
  }
  return elements;
}

void JsonFields::RejectUnknownKeys(const std::set<std::string>& known) const {
  for (auto it = object_.begin(); it != object_.end(); ++it) {
    if (!known.count(it.key())) Fail(it.key(), "unknown field");
  }
}

}  // namespace rovio
