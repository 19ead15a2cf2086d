#include "core/delimited_rows.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/error.h"
#include "core/input_limits.h"

namespace rovio {
namespace {

std::string Trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> SplitAt(const std::string& line, char separator) {
  std::vector<std::string> fields;
  size_t begin = 0;
  while (true) {
    const size_t end = line.find(separator, begin);
    fields.push_back(Trim(line.substr(begin, end == std::string::npos ? std::string::npos : end - begin)));
    if (end == std::string::npos) return fields;
    begin = end + 1;
  }
}

std::vector<std::string> SplitAtSpaces(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream in(line);
  std::string field;
  while (in >> field) fields.push_back(field);
  return fields;
}

}  // namespace

std::vector<DelimitedRow> SplitDelimitedRows(const std::string& text) {
  // The limits of core/input_limits.h; the callers that know the file name check its size first.
  if (text.size() > kMaxTableBytes) {
    throw InputError("", "", "table is " + std::to_string(text.size()) + " bytes, above the limit of " +
                                 std::to_string(kMaxTableBytes) + " bytes (core/input_limits.h)");
  }
  std::vector<DelimitedRow> rows;
  std::istringstream in(text.rfind("\xEF\xBB\xBF", 0) == 0 ? text.substr(3) : text);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string content = Trim(raw);
    if (content.empty() || content[0] == '#') continue;
    // Fields counted before they are made: a line of a million commas must not become a million strings.
    const char separator = content.find(',') != std::string::npos    ? ','
                           : content.find('\t') != std::string::npos ? '\t'
                                                                      : ' ';
    size_t fields = separator == ' ' ? 0 : 1;
    for (size_t i = 0; i < content.size(); ++i) {
      fields += separator == ' ' ? (content[i] != ' ' && content[i] != '\t' && (i == 0 || content[i - 1] == ' ' ||
                                                                               content[i - 1] == '\t'))
                                 : content[i] == separator;
    }
    if (fields > kMaxTableFields) {
      throw InputError("", LineField(line), std::to_string(fields) + " fields, above the limit of " +
                                                std::to_string(kMaxTableFields) + " (core/input_limits.h)");
    }
    DelimitedRow row{line, {}};
    if (content.find(',') != std::string::npos) {
      row.fields = SplitAt(content, ',');
    } else if (content.find('\t') != std::string::npos) {
      row.fields = SplitAt(content, '\t');
    } else {
      row.fields = SplitAtSpaces(content);
      // Only other whitespace (\v, \f) is a blank line too; every row has a field (tests/fuzz/regressions/xy_csv).
      if (row.fields.empty()) continue;
    }
    if (rows.size() == kMaxTableRows) {
      throw InputError("", LineField(line), "more than " + std::to_string(kMaxTableRows) +
                                                " rows, the limit (core/input_limits.h)");
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

bool IsNumberField(const std::string& field) {
  if (field.empty()) return false;
  char* end = nullptr;
  std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size();
}

std::string JoinFields(const DelimitedRow& row) {
  std::string text;
  for (const std::string& f : row.fields) text += (text.empty() ? "" : ",") + f;
  return text;
}

std::string LineField(int line, const std::string& name) {
  return "line " + std::to_string(line) + (name.empty() ? "" : ": " + name);
}

double ParseNumberField(const std::string& field, const std::string& file, int line, const std::string& name) {
  if (field.empty()) throw InputError(file, LineField(line, name), "empty field");
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size()) {
    throw InputError(file, LineField(line, name), "not a number: \"" + field + "\"");
  }
  if (!std::isfinite(value) || errno == ERANGE) {
    throw InputError(file, LineField(line, name), "NaN or infinite value: \"" + field + "\"");
  }
  return value;
}

}  // namespace rovio
