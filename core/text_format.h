#pragma once

#include <string>

namespace rovio {

// `value` with exactly `digits` digits after the point ("%.*f"), for messages
// and reports.
std::string FixedDigits(double value, int digits = 3);

// `text` without leading and trailing spaces, tabs and line breaks.
std::string TrimSpace(const std::string& text);

// FixedDigits, or "–" for a value that is not finite (tables of reports).
std::string FixedOrDash(double value, int digits = 3);

}  // namespace rovio
