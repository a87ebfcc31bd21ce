#pragma once
// The synthetic 4D scanner: writes a scan folder (README "Scan folder format")
// with ground_truth/, from the LeePerrySmith head (assets/, CC BY 3.0,
// Infinite Realities / Lee Perry-Smith) animated by a short procedural
// performance (jaw, smile, frown, pucker, brows, blinks, rigid head motion),
// skinned with a procedural texture that moves with the skin, and "scanned"
// afresh every frame (new sampling and triangulation, holes, noise).
#include <cstdint>
#include <filesystem>

#include "model/core/progress.h"

namespace hf::synth {

enum class TextureOutput { Cylindrical, Atlas };

struct Options {
  int frames = 60;
  int texture_size = 512;      // width = height of each frame's texture, px
  std::uint64_t seed = 1;
  int vertices = 20000;        // approximate vertex count of each scan frame
  double fps = 30.0;
  float noise_mm = 0.15f;      // std. dev. of the scanner's noise along the normal
  bool holes = true;           // random drop-outs beyond eyes and mouth
  std::filesystem::path head_glb;  // empty: assets/LeePerrySmith.glb
};

struct Summary {
  int frames = 0;
  int min_vertices = 0, max_vertices = 0;
  int named_points = 0, material_points = 0;
  double seconds = 0.0;
};

// Writes the folder; files are written atomically. Throws hf::Error.
Summary generate(const std::filesystem::path& out_dir, const Options& options,
                 const Progress& progress = no_progress());

}  // namespace hf::synth
