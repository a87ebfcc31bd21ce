#pragma once
// Shared test helpers. Keep this small.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <string_view>

#include "model/core/atomic_file.h"
#include "model/synth/synth.h"

namespace hf::test {

// A fresh, empty folder under HEIGHTFACE_TEST_TMP (the build tree), unique per
// call; removed again when the object goes out of scope.
class TempDir {
 public:
  explicit TempDir(const std::string& label = "t") {
    static std::atomic<int> counter{0};
#ifdef HEIGHTFACE_TEST_TMP
    std::filesystem::path root = HEIGHTFACE_TEST_TMP;
#else
    std::filesystem::path root = std::filesystem::temp_directory_path() / "heightface-tests";
#endif
    path_ = root / (label + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  // Writes a file inside the folder and returns its path.
  std::filesystem::path write(const std::string& name, std::string_view bytes) const {
    std::filesystem::path p = path_ / name;
    hf::write_file_atomic(p, bytes);
    return p;
  }

 private:
  std::filesystem::path path_;
};

// A small synthetic scan sequence (model/synth: 6 frames, 256 x 256
// textures, ~8000 vertices, seed 1) with ground_truth/, generated once per
// test process and shared by every test that reads it (do not modify it).
inline const std::filesystem::path& small_synth_sequence() {
  static const TempDir dir("synth_small");
  static const bool made = [] {
    hf::synth::Options o;
    o.frames = 6;
    o.texture_size = 256;
    o.vertices = 8000;
    o.seed = 1;
    hf::synth::generate(dir.path(), o);
    return true;
  }();
  (void)made;
  return dir.path();
}

}  // namespace hf::test
