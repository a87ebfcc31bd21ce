#pragma once
// Shared pieces of heightface-cli: argument parsing, the progress bar, exit
// codes. One file per command (cmd_<name>.cpp) implements `int run_<name>(Args&)`.
#include <atomic>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/core/progress.h"

namespace hf::cli {

enum ExitCode : int { kOk = 0, kUserError = 1, kUsage = 2 };

// Thrown for bad usage (unknown flag, missing value); main prints the
// command's help and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Flags as parsed from argv: --name VALUE, --name=VALUE, -o VALUE, booleans.
class Args {
 public:
  // `flags_with_value` lists the flags that take a value ("--frames", "-o");
  // `bool_flags` those that do not. Anything else starting with '-' is a usage error.
  Args(const std::vector<std::string>& argv, const std::vector<std::string>& flags_with_value,
       const std::vector<std::string>& bool_flags);

  const std::vector<std::string>& positional() const { return positional_; }
  std::string positional_at(size_t i, const char* what) const;
  bool has(const std::string& flag) const;
  std::optional<std::string> get(const std::string& flag) const;
  std::string get_or(const std::string& flag, const std::string& fallback) const;
  int get_int(const std::string& flag, int fallback) const;
  double get_double(const std::string& flag, double fallback) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> bools_;
};

// Global flags every command takes.
struct Globals {
  bool quiet = false;
  bool json = false;
};

// The flag set by Ctrl-C (SIGINT) or SIGTERM; long stages stop at their next
// progress step and the command exits 1 with "cancelled".
const std::atomic<bool>* cancel_flag();

// A progress bar on stderr: redrawn in place on a terminal, plain lines (one
// per 10 %) otherwise, nothing with --quiet.
Progress make_progress(const Globals& g);
void finish_progress(const Globals& g);

// A command registers itself from its own file:
//   static const Command kSynth{"synth", "write a synthetic scan sequence", kHelp, &run};
// `order` sorts the --help listing (pipeline order).
struct Command {
  using Fn = int (*)(const std::vector<std::string>& argv, const Globals& g);
  Command(const char* name, const char* summary, const char* help, Fn fn, int order);
  const char* name;
  const char* summary;
  const char* help;  // full text for `heightface-cli NAME --help`
  Fn fn;
  int order;
};
const std::vector<const Command*>& commands();

// Prints a --json summary object or a human line.
void print_json(const std::string& json_text);

}  // namespace hf::cli
