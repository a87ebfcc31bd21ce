#pragma once
// Building the appearance model from encoded frames (issue 5): Procrustes
// alignment of the coarse shapes, block weighting, and PCA by the N x N Gram
// ("snapshot") method: the D x D covariance is never formed. The frames are
// streamed in one at a time; their unmasked height and texture texels are
// kept as float32, in memory when they fit under the memory limit and in a
// scratch file otherwise, and the Gram matrices are accumulated from column
// chunks of that store in double precision, so memory stays bounded by
//   N * 4M * 4 bytes (the store, when in memory) + K * (3L + 4M) * 4 bytes (the modes)
//   + chunk buffers (about 64 MiB).
#include <cstddef>
#include <filesystem>
#include <memory>
#include <vector>

#include "model/core/progress.h"
#include "model/pca/appearance_model.h"

namespace hf::pca {

enum class Storage {
  Auto,    // memory when N * 4M * 4 bytes fit under memory_limit_bytes, else disk
  Memory,  // always memory; hf::Error up front when it would exceed the limit
  Disk,    // always a scratch file
};

struct BuildOptions {
  AlignOptions align;
  BlockWeighting weighting = BlockWeighting::EqualVariance;
  BlockWeights weights;  // used with BlockWeighting::Manual
  // Modes kept: `modes` > 0 keeps that many (at most the data's rank);
  // otherwise the fewest whose cumulative variance reaches variance_fraction.
  int modes = 0;
  double variance_fraction = 0.98;
  double fps = 30.0;
  Storage storage = Storage::Auto;
  // Bytes the texel store and the modes may take in memory; 0: half the
  // machine's physical memory.
  std::size_t memory_limit_bytes = 0;
  // Folder for the scratch file of Storage::Disk; empty: the system's temp folder.
  std::filesystem::path scratch_dir;
  bool keep_gram = true;  // keep TrainingGram in the model (needed by evaluate())
};

// Bytes the texel store takes for n frames of M unmasked texels.
std::size_t store_bytes(int num_frames, int num_texels);
// Half the physical memory (the default memory limit).
std::size_t default_memory_limit();

// Streaming builder: add() each encoded frame once (the frame may be freed
// afterwards), then build(). Not copyable; one thread at a time.
class ModelBuilder {
 public:
  // topology: the coarse topology every frame was encoded with; mask: R x R
  // CV_8UC1 in mean-shape image space, 255 = leave out, 0 = model (an empty
  // Mat models every texel).
  // expected_frames, when known (> 0), lets the memory check happen now.
  // Throws hf::Error for inconsistent inputs or when the data cannot fit.
  ModelBuilder(const geom::CoarseTopology& topology, const cv::Mat& mask,
               const BuildOptions& options, int expected_frames = 0);
  ~ModelBuilder();
  ModelBuilder(const ModelBuilder&) = delete;
  ModelBuilder& operator=(const ModelBuilder&) = delete;

  // Copies the frame's shape and unmasked texels. Throws hf::Error naming the
  // frame when its sizes or types do not match the topology, or it holds NaN.
  void add(const geom::EncodedFrame& frame);
  int num_frames() const;
  bool on_disk() const;  // whether the store is a scratch file

  // Aligns, weights, runs PCA and computes the modes. Needs >= 2 frames.
  // Progress stages: "aligning", "Gram matrix", "modes".
  AppearanceModel build(const Progress& progress = no_progress());

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience for frames already in memory (tests, small sequences).
AppearanceModel build_model(const geom::CoarseTopology& topology, const cv::Mat& mask,
                            const std::vector<geom::EncodedFrame>& frames,
                            const BuildOptions& options = {},
                            const Progress& progress = no_progress());

// The number of modes BuildOptions selects from descending eigenvalues.
int select_modes(const Eigen::VectorXd& eigenvalues, int modes, double variance_fraction);

}  // namespace hf::pca
