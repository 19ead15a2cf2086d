#pragma once

#include <stdexcept>
#include <string>

namespace rovio {

// Bad input from a file or the command line. The message is one line:
// "FILE: FIELD: PROBLEM" (file or field omitted when unknown), ready for stderr.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& field, const std::string& problem);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string field_;
  std::string problem_;
};

}  // namespace rovio
