#include "core/text_format.h"

#include <cmath>
#include <cstdio>

namespace rovio {

std::string FixedDigits(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

std::string FixedOrDash(double value, int digits) { return std::isfinite(value) ? FixedDigits(value, digits) : "–"; }

std::string TrimSpace(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

}  // namespace rovio
