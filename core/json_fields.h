#pragma once

// Validated access to one JSON object of an input file. Every getter checks the
// type, finiteness and range of its field and throws InputError naming the file
// and the field's full path ("heads.down.height_m") when something is wrong.

#include <nlohmann/json.hpp>

#include <array>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"

namespace rovio {

using Json = nlohmann::json;

// Parses a whole JSON file; a missing file or a syntax error is an InputError.
// A finite number, or null (JSON has no NaN or infinity).
Json NumberOrNull(double value);

Json ReadJsonFile(const std::string& path);
Json ParseJsonText(const std::string& text, const std::string& origin);

class JsonFields {
 public:
  // `path` is the dotted location of `object` inside the file ("" at the top).
  JsonFields(const Json& object, std::string file, std::string path = "");

  bool Has(const std::string& key) const;

  double Number(const std::string& key, double min = -std::numeric_limits<double>::max(),
                double max = std::numeric_limits<double>::max()) const;
  double NumberOr(const std::string& key, double fallback,
                  double min = -std::numeric_limits<double>::max(),
                  double max = std::numeric_limits<double>::max()) const;
  int Integer(const std::string& key, int min = std::numeric_limits<int>::min(),
              int max = std::numeric_limits<int>::max()) const;
  int IntegerOr(const std::string& key, int fallback, int min = std::numeric_limits<int>::min(),
                int max = std::numeric_limits<int>::max()) const;
  bool BoolOr(const std::string& key, bool fallback) const;
  std::string String(const std::string& key) const;
  std::string StringOr(const std::string& key, const std::string& fallback) const;
  // A string that must be one of `allowed`.
  std::string Choice(const std::string& key, const std::set<std::string>& allowed) const;
  std::string ChoiceOr(const std::string& key, const std::set<std::string>& allowed,
                       const std::string& fallback) const;
  // A fixed-size array of finite numbers.
  std::vector<double> Numbers(const std::string& key, size_t count,
                              double min = -std::numeric_limits<double>::max(),
                              double max = std::numeric_limits<double>::max()) const;
  // Any-length array of finite numbers (count between min_count and max_count).
  std::vector<double> NumberList(const std::string& key, size_t min_count, size_t max_count) const;

  JsonFields Object(const std::string& key) const;
  std::optional<JsonFields> OptionalObject(const std::string& key) const;
  // Elements of an array field that must be objects.
  std::vector<JsonFields> ObjectArray(const std::string& key) const;
  const Json& Raw(const std::string& key) const;

  // Rejects keys not in `known`: a misspelt field must not be silently ignored.
  void RejectUnknownKeys(const std::set<std::string>& known) const;

  // An InputError for `key` of this object.
  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const;

  const std::string& file() const { return file_; }
  std::string PathOf(const std::string& key) const;
  const Json& json() const { return object_; }

 private:
  const Json& Require(const std::string& key) const;

  const Json& object_;
  std::string file_;
  std::string path_;
};

}  // namespace rovio
