#include "calib/points_csv.h"

#include "core/atomic_file.h"
#include "core/delimited_rows.h"
#include "core/error.h"
#include "core/input_limits.h"

namespace rovio {
namespace {

constexpr const char* kHeader = "distance_m,head,row[,row_up]";

// The header row, when the first row is one (its first field is not a
// number); whether it names the row_up column. InputError for any other header.
bool ReadHeader(const DelimitedRow& row, const std::string& file, bool* has_header) {
  *has_header = !IsNumberField(row.fields.front());
  if (!*has_header) return row.fields.size() == 4;
  const bool three = row.fields == std::vector<std::string>{"distance_m", "head", "row"};
  const bool four = row.fields == std::vector<std::string>{"distance_m", "head", "row", "row_up"};
  if (!three && !four) {
    const std::string found = JoinFields(row);
    throw InputError(
        file, LineField(row.line),
        std::string("unknown header: expected \"") + kHeader + "\" (or no header), found \"" + found + "\"");
  }
  return four;
}

CalibrationPoint ParsePoint(const DelimitedRow& row, bool has_row_up, bool fixed_columns, const std::string& file) {
  const size_t count = row.fields.size();
  const bool count_ok = fixed_columns ? count == (has_row_up ? 4u : 3u) : (count == 3 || count == 4);
  if (!count_ok) {
    throw InputError(file, LineField(row.line),
                     std::to_string(count) + " fields, expected " +
                         (fixed_columns ? std::to_string(has_row_up ? 4 : 3) : std::string("3 or 4")) + " (" + kHeader +
                         ")");
  }
  CalibrationPoint p;
  p.line = row.line;
  p.distance_m = ParseNumberField(row.fields[0], file, row.line, "distance_m");
  if (!(p.distance_m > 0.0)) {
    throw InputError(file, LineField(row.line, "distance_m"), "must be > 0, got " + row.fields[0]);
  }
  p.head = ParseHead(row.fields[1], file, LineField(row.line, "head"));
  p.row_px = ParseNumberField(row.fields[2], file, row.line, "row");
  if (count == 4 && !row.fields[3].empty()) {
    if (p.head != Head::kDown) {
      throw InputError(file, LineField(row.line, "row_up"), "only a \"down\" line can carry the up head's row");
    }
    p.row_up_px = ParseNumberField(row.fields[3], file, row.line, "row_up");
  }
  return p;
}

}  // namespace

std::vector<CalibrationPoint> ParsePointsCsv(const std::string& text, const std::string& file) {
  const std::vector<DelimitedRow> rows = NamingFile(file, [&] { return SplitDelimitedRows(text); });
  if (rows.empty()) throw InputError(file, "", std::string("no points (the file is empty; expected ") + kHeader + ")");
  bool has_header = false;
  const bool has_row_up = ReadHeader(rows.front(), file, &has_header);
  std::vector<CalibrationPoint> points;
  for (size_t i = has_header ? 1 : 0; i < rows.size(); ++i) {
    points.push_back(ParsePoint(rows[i], has_row_up, has_header, file));
  }
  if (points.empty()) throw InputError(file, "", "no points after the header");
  return points;
}

std::vector<CalibrationPoint> ReadPointsCsv(const std::string& path) {
  CheckFileSizeLimit(path, kMaxTableBytes, "a table");  // before reading it (core/input_limits.h)
  return ParsePointsCsv(ReadFileBytes(path), path);
}

}  // namespace rovio
