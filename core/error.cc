#include "core/error.h"

namespace rovio {
namespace {

std::string FormatInputError(const std::string& file, const std::string& field,
                             const std::string& problem) {
  std::string message;
  if (!file.empty()) message += file + ": ";
  if (!field.empty()) message += field + ": ";
  message += problem;
  // One line on stderr, whatever the problem text holds.
  for (char& c : message) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return message;
}

}  // namespace

InputError::InputError(const std::string& file, const std::string& field,
                       const std::string& problem)
    : std::runtime_error(FormatInputError(file, field, problem)),
      file_(file),
      field_(field),
      problem_(problem) {}

}  // namespace rovio
