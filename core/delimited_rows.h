#pragma once

// Small hand-written tables (CSV as people write them): a header is optional,
// blank lines and lines starting with '#' are skipped, and fields are
// separated by commas, or else by tabs, or else by runs of spaces. Readers of
// points files, fit-curve's x,y files and calibration tables share this.

#include <string>
#include <vector>

namespace rovio {

struct DelimitedRow {
  int line = 0;                     // 1-based line in the file
  std::vector<std::string> fields;  // trimmed
};

// The non-blank, non-comment lines of `text`, split into fields. A UTF-8
// byte-order mark and carriage returns are dropped. A line holding a comma is
// split at commas (empty fields kept), else one holding a tab at tabs, else at
// runs of spaces.
std::vector<DelimitedRow> SplitDelimitedRows(const std::string& text);

// True when the whole field is a number (finite or not), as a header test.
bool IsNumberField(const std::string& field);

// The field as a finite number; InputError "FILE: line N: NAME: problem" when
// it is empty, not a number, NaN or infinite.
double ParseNumberField(const std::string& field, const std::string& file, int line, const std::string& name);

// The row's fields joined by commas, to quote a line back in an error.
std::string JoinFields(const DelimitedRow& row);

// "line N" or "line N: NAME", the field part of an InputError.
std::string LineField(int line, const std::string& name = "");

}  // namespace rovio
