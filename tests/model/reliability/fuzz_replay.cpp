// Every fuzz corpus file and every input that once crashed a reader
// (tests/fuzz/corpus/<name>/, tests/fuzz/regressions/<name>/), replayed
// through the readers in every build, not only in the clang fuzz build: a
// reader must parse it or throw hf::Error, nothing else.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "model/core/atomic_file.h"
#include "tests/fuzz/targets.h"

namespace fs = std::filesystem;

namespace {

fs::path fuzz_dir() { return fs::path(HEIGHTFACE_ASSETS_DIR).parent_path() / "tests" / "fuzz"; }

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST_CASE("fuzz inputs: every reader has a fuzz target and a seed corpus", "[reliability][fuzz]") {
  for (const auto& t : hf::fuzz::targets()) {
    INFO(t.name);
    CHECK(fs::exists(fuzz_dir() / (std::string(t.name) + ".cpp")));
    CHECK(!files_in(fuzz_dir() / "corpus" / t.name).empty());
  }
}

TEST_CASE("fuzz inputs: corpus and past crashes parse or fail with hf::Error in every reader",
          "[reliability][fuzz]") {
  std::vector<fs::path> inputs;
  int regressions = 0;
  for (const auto& t : hf::fuzz::targets()) {
    for (const auto& f : files_in(fuzz_dir() / "corpus" / t.name)) inputs.push_back(f);
    for (const auto& f : files_in(fuzz_dir() / "regressions" / t.name)) {
      inputs.push_back(f);
      ++regressions;
    }
  }
  REQUIRE(regressions >= 3);
  // Each input goes through its own reader and through all the others.
  for (const auto& t : hf::fuzz::targets())
    for (const auto& f : inputs) {
      INFO(t.name << " <- " << fs::relative(f, fuzz_dir()).string());
      const std::string bytes = hf::read_file(f);
      CHECK_NOTHROW(hf::fuzz::run(t.read, bytes));
    }
}

TEST_CASE("fuzz inputs: the model-folder target's seeds are the files of a valid model",
          "[reliability][fuzz]") {
  // Each seed is <index byte><file>; the unmodified files load.
  const auto& fx = hf::fuzz::model_folder_fixture();
  REQUIRE(fx.files.size() >= 6);
  for (size_t i = 0; i < fx.files.size(); ++i) {
    INFO(fx.files[i].string());
    std::string seed(1, static_cast<char>(i));
    seed += hf::read_file(fx.base / fx.files[i]);
    CHECK_NOTHROW(hf::fuzz::model_folder(seed));
  }
  // A damaged file is refused with a message naming it.
  for (size_t i = 0; i < fx.files.size(); ++i) {
    INFO(fx.files[i].string());
    std::string seed(1, static_cast<char>(i));
    seed += "damaged";
    CHECK_THROWS_WITH(hf::fuzz::model_folder(seed),
                      Catch::Contains(fx.files[i].filename().string()));
  }
}

// Writes tests/fuzz/corpus/model_folder/ (run by hand after the model format
// changes: heightface_tests "[fuzz-seeds]").
TEST_CASE("fuzz inputs: write the model-folder seeds", "[.][fuzz-seeds]") {
  const auto& fx = hf::fuzz::model_folder_fixture();
  const fs::path out = fuzz_dir() / "corpus" / "model_folder";
  fs::create_directories(out);
  for (size_t i = 0; i < fx.files.size(); ++i) {
    std::string name = fx.files[i].string();
    std::replace(name.begin(), name.end(), '/', '_');
    std::string seed(1, static_cast<char>(i));
    seed += hf::read_file(fx.base / fx.files[i]);
    hf::write_file_atomic(out / name, seed);
  }
}
