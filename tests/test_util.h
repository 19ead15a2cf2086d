#pragma once

// Helpers shared by the tests.

#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"

namespace rovio {

// Runs `action`, which must throw InputError, and returns the error.
inline InputError ThrowsInputError(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError("", "", "");
}

}  // namespace rovio
