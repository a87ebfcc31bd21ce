#pragma once
// Runs the Node.js checks of tests/js (Khronos glTF-Validator, three.js
// GLTFLoader) from C++ tests. The npm packages are installed with `npm ci
// --prefix tests/js` by the set-up; when they are missing the first test that
// needs them installs them (under a file lock, as ctest runs tests in
// parallel). Without node at all the checks are skipped with a warning.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace hf::test {

inline std::filesystem::path js_dir() {
  return std::filesystem::path(HEIGHTFACE_ASSETS_DIR).parent_path() / "tests" / "js";
}

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr together
};

inline CommandResult run_command(const std::string& cmd, const std::filesystem::path& log) {
  std::filesystem::create_directories(log.parent_path());
  const int rc = std::system((cmd + " > " + shell_quote(log.string()) + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, ss.str()};
}

// True when node is on PATH and tests/js/node_modules holds the tools
// (installing them if needed). False, with a WARN, when node is absent.
inline bool node_tools_ready(const std::filesystem::path& tmp) {
  if (std::system("command -v node > /dev/null 2>&1") != 0) {
    WARN(
        "node is not installed: skipping the glTF-Validator and three.js checks (install Node.js "
        "and run "
        "`npm ci --prefix tests/js`)");
    return false;
  }
  const auto dir = js_dir();
  auto ready = [&] {
    return std::filesystem::exists(dir / "node_modules" / "gltf-validator" / "package.json") &&
           std::filesystem::exists(dir / "node_modules" / "three" / "package.json");
  };
  if (!ready()) {
    const std::string q = shell_quote(dir.string());
    const CommandResult r = run_command(
        "cd " + q +
            " && flock .npm-install.lock sh -c '[ -f node_modules/three/package.json ] && "
            "[ -f node_modules/gltf-validator/package.json ] || npm ci --no-audit --no-fund'",
        tmp / "npm-ci.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
  }
  REQUIRE(ready());
  return true;
}

inline CommandResult run_node(const std::string& script, const std::filesystem::path& file,
                              const std::filesystem::path& log) {
  return run_command(
      "node " + shell_quote((js_dir() / script).string()) + " " + shell_quote(file.string()), log);
}

}  // namespace hf::test
