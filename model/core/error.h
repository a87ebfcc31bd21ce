#pragma once
// Errors a user can cause (a bad file, a missing texture, a sequence that
// cannot be tracked). Thrown by model/, caught only in app/, where the GUI
// shows them and the CLI prints them and exits with status 1.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace hf {

// A user-facing error. what() is a complete sentence: which file (and line or
// frame), what is wrong, and what to do about it.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Thrown when a long operation sees its cancel flag set.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled by the user") {}
};

// "FILE:LINE: PROBLEM" for parse errors; line 0 means "no line".
inline Error parse_error(const std::filesystem::path& file, long line, const std::string& problem) {
  std::string where = file.string();
  if (line > 0) where.append(":").append(std::to_string(line));
  where.append(": ").append(problem);
  return Error(where);
}

}  // namespace hf
