// Error tiers (DEVELOPERS.md): MRLOC_CHECK for bugs (InternalError), typed exceptions with
// FILE:LINE context for bad input (InputError), bad usage (UsageError). Only the CLI top level
// turns them into a message and an exit code; library code never exits.
#pragma once

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mrloc {

// The user's to fix: bad input or bad usage. Exit code 2.
class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input data: a file that is missing, malformed or inconsistent.
class InputError : public UserError {
 public:
  // line == 0 means the whole file (no line applies).
  InputError(std::filesystem::path file, long line, const std::string& what)
      : UserError(Format(file, line, what)), file_(std::move(file)), line_(line), message_(what) {}
  explicit InputError(const std::string& what) : UserError(what), line_(0), message_(what) {}

  const std::filesystem::path& file() const { return file_; }
  long line() const { return line_; }
  // The message without the FILE:LINE prefix.
  const std::string& message() const { return message_; }

 private:
  static std::string Format(const std::filesystem::path& file, long line, const std::string& what) {
    std::ostringstream os;
    os << file.string();
    if (line > 0) os << ':' << line;
    os << ": " << what;
    return os.str();
  }
  std::filesystem::path file_;
  long line_;
  std::string message_;
};

// Bad usage: an invalid option value or combination.
class UsageError : public UserError {
 public:
  using UserError::UserError;
};

// A violated internal invariant: a bug in mrloc. Exit code 1.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

}  // namespace mrloc
