#pragma once
// Runs the heightface-cli binary of this build (HEIGHTFACE_CLI_PATH) for the
// CLI tests: its exit status and what it printed.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <string>

namespace hf::test {

struct CliRun {
  int status = -1;  // the exit status; -1 when it did not exit normally
  std::string out;
};

enum class Stderr { Merge, Drop };

// `args` are appended to the binary's path as shell words (quote paths with
// shell_quote); stdout is captured, and stderr with it unless dropped.
inline CliRun run_cli(const std::string& args, Stderr err = Stderr::Merge) {
  const std::string cmd = std::string(HEIGHTFACE_CLI_PATH) + " " + args +
                          (err == Stderr::Merge ? " 2>&1" : " 2>/dev/null");
  CliRun r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace hf::test
