#pragma once
// The one exception hierarchy of motionkit. The command line maps InputError and
// OptionError to exit code 2 (the user can fix the input) and every other Error to 1.

#include <stdexcept>
#include <string>

namespace motionkit {

// Base of every error motionkit throws on purpose.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Bad input data: a file that cannot be parsed, a trial that breaks a rule of the data
// model. The message names the file, the line or trial, and the rule broken.
class InputError : public Error {
 public:
  using Error::Error;
};

// An option or options-struct field with a value outside its rule. The message names the
// field, the value and the rule.
class OptionError : public Error {
 public:
  using Error::Error;
};

// A failure of the environment rather than of the input: a file that cannot be created,
// an HDF5 call that fails on write.
class IoError : public Error {
 public:
  using Error::Error;
};

// Formats a double the way every message in motionkit shows numbers (shortest round trip).
std::string format_number(double value);

}  // namespace motionkit
