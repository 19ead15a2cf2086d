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

}  // namespace rovio
