// Errors with context. Every failure a user can cause is one of these: a one-line message
// naming the file (and line) and what is wrong. Nothing in anyrig uses assert for input.
#pragma once
#include <stdexcept>
#include <string>

namespace anyrig {

/// Bad input data: a file that cannot be read or parsed, a model of another version, data
/// that makes a stage impossible. The command line maps it to exit code 1.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  /// "FILE:LINE: what" (line 0 leaves the line out).
  InputError(const std::string& file, long line, const std::string& what)
      : std::runtime_error(line > 0 ? file + ":" + std::to_string(line) + ": " + what
                                    : file + ": " + what) {}
};

/// Bad usage: an option value out of range, a combination that makes no sense. Exit code 2.
/// Parameter structs throw std::invalid_argument from their check(); the command line maps
/// that to exit code 2 as well.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A compute backend failed (a Vulkan call, a device lost). Exit code 1 as well, naming the call.
class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace anyrig
