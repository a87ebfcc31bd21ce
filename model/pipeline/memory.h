#pragma once
// The memory a model build needs, estimated before any work starts from the
// folder's listing alone (frames, texture size, frame 0's mesh file size) and
// the options, and checked against what the machine has free
// (/proc/meminfo MemAvailable). docs/reliability.md lists the terms.
#include <cstddef>
#include <filesystem>
#include <string>

#include "model/pca/build.h"

namespace hf::pipeline {

// Bytes of each resident term of a build; all upper bounds except `modes`,
// which assumes the modes kept (BuildOptions::pca.modes, else at most
// kNominalModes; the PCA checks the real count again once it is known).
struct MemoryEstimate {
  std::size_t tracking = 0;    // every frame's grey pyramid (uint8, 4/3 x W x H), when tracking
  std::size_t frame = 0;       // one frame in flight: colour texture, mesh, encoding images
  std::size_t store = 0;       // the training data N x 4 R^2 float32, when held in memory
  std::size_t modes = 0;       // K x 4 R^2 float32 mode images plus the shape modes
  std::size_t work = 0;        // Gram matrices and column-chunk buffers
  bool store_on_disk = false;  // the training data go to a scratch file instead
  std::size_t total() const { return tracking + frame + store + modes + work; }
  // "2.31 GiB (tracking 0.10 GiB, one frame 0.02 GiB, ...)"
  std::string describe() const;
};

inline constexpr int kNominalModes = 50;

// frames N, texture W x H, `mesh_file_bytes` of frame 0's OBJ/PLY (an OBJ's
// size is close to its in-memory mesh), model resolution R, whether the
// landmarks are tracked (no tracks file), the PCA's options (storage, memory
// limit, modes).
MemoryEstimate estimate_build_memory(int frames, int texture_width, int texture_height,
                                     std::size_t mesh_file_bytes, int image_size, bool tracking,
                                     const pca::BuildOptions& pca);

// MemAvailable from /proc/meminfo in bytes; 0 when it cannot be read.
std::size_t available_memory();

// This process's resident memory now (VmRSS of /proc/self/status) in bytes;
// 0 when it cannot be read. The estimate's terms are what a build adds to it:
// its peak RSS is about resident_memory() at the start + estimate.total()
// (the command-line tool starts at about 55 MiB: code and libraries).
std::size_t resident_memory();

// Throws hf::Error naming `scan_dir`, the estimate's terms and `available`
// when the estimate exceeds it, with what to do. available == 0: no check.
void check_build_memory(const MemoryEstimate& estimate, std::size_t available,
                        const std::filesystem::path& scan_dir, int frames, int image_size);

}  // namespace hf::pipeline
