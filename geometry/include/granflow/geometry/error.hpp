#pragma once
#include <stdexcept>
#include <string>

namespace granflow {

/// Bad input: a file, option or value the user must change. The message names the item
/// and what is allowed. The command line maps it to exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run that cannot go on (an overlap guard, a NaN, a grain leaving the cell). The
/// message names the cause and the step. The command line maps it to exit code 3.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granflow
