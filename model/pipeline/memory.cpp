#include "model/pipeline/memory.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "model/core/error.h"
#include "model/core/units.h"

namespace hf::pipeline {

std::string MemoryEstimate::describe() const {
  std::string s = gib(total()) + " (";
  if (tracking) s += "tracking pyramids " + gib(tracking) + ", ";
  s += "one frame " + gib(frame) + ", training data " + (store_on_disk ? "on disk" : gib(store)) +
       ", modes " + gib(modes) + ", PCA work " + gib(work) + ")";
  return s;
}

MemoryEstimate estimate_build_memory(int frames, int texture_width, int texture_height,
                                     std::size_t mesh_file_bytes, int image_size, bool tracking,
                                     const pca::BuildOptions& pca) {
  MemoryEstimate e;
  const std::size_t N = static_cast<std::size_t>(std::max(0, frames));
  const std::size_t WH = static_cast<std::size_t>(std::max(0, texture_width)) *
                         static_cast<std::size_t>(std::max(0, texture_height));
  const std::size_t R2 =
      static_cast<std::size_t>(image_size) * static_cast<std::size_t>(image_size);
  // The tracker keeps a uint8 Gaussian pyramid of every frame (1 + 1/4 + ... < 4/3).
  if (tracking) e.tracking = N * WH * 4 / 3;
  // One frame: the BGR texture and its float copies during warping (3 + 12
  // bytes a pixel), the mesh (about its file size, twice while parsing), and
  // the encoder's R x R images (texture, height, missing, ray data: ~64 bytes a
  // texel), and the build cache's copy of the encoded frame (its row and the
  // file's bytes: 2 x 16 bytes a texel).
  e.frame = WH * 15 + 2 * mesh_file_bytes + R2 * 96;
  // The training data: every unmasked texel (at most R^2) x 4 floats per frame.
  const std::size_t store = pca::store_bytes(frames, image_size * image_size);
  const std::size_t limit =
      pca.memory_limit_bytes ? pca.memory_limit_bytes : pca::default_memory_limit();
  e.store_on_disk =
      pca.storage == pca::Storage::Disk || (pca.storage == pca::Storage::Auto && store > limit);
  e.store = e.store_on_disk ? 0 : store;
  const std::size_t K = static_cast<std::size_t>(
      std::max(1, std::min(frames - 1, pca.modes > 0 ? pca.modes : kNominalModes)));
  e.modes = K * 4 * R2 * sizeof(float);
  // Three N x N Gram matrices, their combination and eigenvectors in double,
  // and per worker thread one column chunk (16 MiB of doubles, its float
  // copy, and its product with the modes).
  const std::size_t threads = std::max(1u, std::thread::hardware_concurrency());
  e.work = 6 * N * N * sizeof(double) + threads * 3 * (std::size_t{16} << 20);
  return e;
}

std::size_t available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream ss(line.substr(13));
    unsigned long long kib = 0;
    std::string unit;
    if (ss >> kib >> unit && unit == "kB") return static_cast<std::size_t>(kib) * 1024;
    return 0;
  }
  return 0;
}

std::size_t resident_memory() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) != 0) continue;
    std::istringstream ss(line.substr(6));
    unsigned long long kib = 0;
    std::string unit;
    if (ss >> kib >> unit && unit == "kB") return static_cast<std::size_t>(kib) * 1024;
    return 0;
  }
  return 0;
}

void check_build_memory(const MemoryEstimate& e, std::size_t available,
                        const std::filesystem::path& scan_dir, int frames, int image_size) {
  if (available == 0 || e.total() <= available) return;
  std::string what_to_do;
  if (!e.store_on_disk && e.store > 0)
    what_to_do += "pass --memory-limit (GiB) so the training data go to a scratch file, ";
  if (e.tracking > e.total() / 4) what_to_do += "track once and pass --tracks, ";
  what_to_do += "lower --resolution, keep fewer --modes, use fewer frames, or free memory";
  throw Error(scan_dir.string() + ": building a model of " + std::to_string(frames) +
              " frames at " + std::to_string(image_size) + "^2 needs about " + e.describe() +
              " of memory, but only " + gib(available) +
              " are available (MemAvailable in /proc/meminfo); " + what_to_do);
}

}  // namespace hf::pipeline
