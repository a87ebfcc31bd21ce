// Nothing lost (issue 9 item 4): `heightface-cli build` killed with SIGKILL at
// random moments never leaves the model folder unloadable. CI runs 5 kills;
//   HEIGHTFACE_SIGKILL_ITERATIONS=20 build/tests/heightface_tests "[sigkill]"
// runs the 20 of docs/reliability.md.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <random>
#include <thread>

#include "model/core/error.h"
#include "model/pca/model_io.h"
#include "tests/helpers.h"
#include "tests/model/reliability/fixtures.h"

extern char** environ;

using namespace hf;
namespace fs = std::filesystem;

namespace {

// Starts heightface-cli with `args` (stdout and stderr to /dev/null).
pid_t spawn_cli(const std::vector<std::string>& args) {
  std::vector<std::string> all{HEIGHTFACE_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0)
    throw Error(std::string(HEIGHTFACE_CLI_PATH) + ": cannot start it (" + std::strerror(rc) + ")");
  return pid;
}

int wait_status(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// The model folder's temporary siblings ("model.tmp...", "model.old..."; not
// the build cache "model.cache").
int siblings(const fs::path& dir) {
  int n = 0;
  const std::string name = dir.filename().string();
  for (const auto& e : fs::directory_iterator(dir.parent_path())) {
    std::string f = e.path().filename().string();
    if (f != name && f != name + ".cache" && f.rfind(name + ".", 0) == 0) ++n;
  }
  return n;
}

// Whether the writer `pid` left a temporary sibling of the model folder.
bool has_sibling_of(const fs::path& dir, pid_t pid) {
  const std::string prefix = dir.filename().string() + ".tmp" + std::to_string(pid) + "_";
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return true;
  return false;
}

}  // namespace

TEST_CASE("nothing lost: SIGKILL during heightface-cli build leaves the previous model loadable",
          "[reliability][sigkill]") {
  hf::test::TempDir tmp("sigkill");
  hf::test::Dome d = hf::test::write_dome(tmp.path(), hf::test::varied(8));
  const fs::path model = tmp / "model";
  const std::vector<std::string> args{
      "--quiet",  "build",           d.scan.string(), "-o", model.string(),
      "--tracks", d.tracks.string(), "--resolution",  "64"};

  // The previous model, and how long one whole build takes.
  auto t0 = std::chrono::steady_clock::now();
  int status = wait_status(spawn_cli(args));
  const double expected_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  REQUIRE(pca::load_model(model).num_frames() == d.frames);

  // Odd iterations rebuild from the build cache (model.cache, written by the
  // first build), which is much faster: their kills spread over its duration.
  std::vector<std::string> cached_args = args;
  t0 = std::chrono::steady_clock::now();
  status = wait_status(spawn_cli(cached_args));
  const double cached_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(WIFEXITED(status));
  std::vector<std::string> full_args = args;
  full_args.push_back("--no-cache");

  int iterations = 5;
  if (const char* env = std::getenv("HEIGHTFACE_SIGKILL_ITERATIONS"))
    iterations = std::max(1, std::atoi(env));
  std::mt19937 rng(std::random_device{}());
  int killed = 0, killed_mid_write = 0;
  for (int i = 0; i < iterations; ++i) {
    const bool from_cache = i % 2 == 1;
    const double wait_s =
        std::uniform_real_distribution<double>(0.0, from_cache ? cached_s : expected_s)(rng);
    pid_t pid = spawn_cli(from_cache ? cached_args : full_args);
    std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
    ::kill(pid, SIGKILL);
    status = wait_status(pid);
    if (WIFSIGNALED(status)) {
      ++killed;
      if (has_sibling_of(model, pid)) ++killed_mid_write;  // it was writing the new model folder
    } else {
      CHECK(WEXITSTATUS(status) == 0);
    }
    INFO("iteration " << i << ", killed after " << wait_s << " s of " << expected_s << " s");
    pca::AppearanceModel m;
    REQUIRE_NOTHROW(m = pca::load_model(model));
    CHECK(m.num_frames() == d.frames);
    CHECK(m.num_modes() >= 1);
  }
  WARN(killed << " of " << iterations << " builds killed (" << killed_mid_write
              << " while writing the model folder), the model loaded after each; one build takes "
              << expected_s << " s, " << cached_s << " s from the cache");

  // A build that completes clears what the killed ones left beside the folder.
  status = wait_status(spawn_cli(args));
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(siblings(model) == 0);
  CHECK(pca::load_model(model).num_frames() == d.frames);
}

TEST_CASE("nothing lost: a model folder orphaned between two renames is put back",
          "[reliability]") {
  // A writer on a file system without RENAME_EXCHANGE, killed between moving
  // the old folder aside and moving the new one in, leaves only "model.old<pid>_<n>".
  hf::test::TempDir tmp("orphan");
  hf::test::Dome d = hf::test::write_dome(tmp.path(), hf::test::varied(3), 64);
  const fs::path model = tmp / "model";
  pid_t dead = 0;
  {
    pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    wait_status(child);
    dead = child;  // a process id that no longer runs
  }
  const fs::path orphan = tmp / ("model.old" + std::to_string(dead) + "_7");
  const fs::path stale = tmp / ("model.tmp" + std::to_string(dead) + "_8");
  // A valid model in the orphan's place: the first save writes it, then it is moved aside.
  int status = wait_status(spawn_cli({"--quiet", "build", d.scan.string(), "-o", model.string(),
                                      "--tracks", d.tracks.string(), "--resolution", "32"}));
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  fs::rename(model, orphan);
  fs::create_directories(stale / "modes");
  pca::AppearanceModel m = pca::load_model(orphan);
  // The next save puts the orphan back first, then replaces it atomically.
  pca::save_model(model, m);
  CHECK_FALSE(fs::exists(orphan));
  CHECK_FALSE(fs::exists(stale));
  CHECK(pca::load_model(model).num_frames() == d.frames);
}
