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
#include "model/synth/performance.h"

namespace hf::synth {

enum class TextureOutput { Cylindrical, Atlas };

struct Options {
  int frames = 60;
  int texture_size = 512;  // width = height of each frame's texture, px
  std::uint64_t seed = 1;
  int vertices = 20000;  // approximate vertex count of each scan frame
  double fps = 30.0;
  PerformanceKind performance = PerformanceKind::Gentle;
  float noise_mm = 0.15f;          // std. dev. of the scanner's noise along the normal
  bool holes = true;               // random drop-outs beyond eyes and mouth
  std::filesystem::path head_glb;  // empty: assets/LeePerrySmith.glb
};

// How hard a generated performance is, from its truth: what a real capture
// is compared on (lip gap, head pose ranges, skin motion).
struct PerformanceStats {
  double duration_s = 0.0;
  float lip_gap_min_mm = 0, lip_gap_max_mm = 0;                // lip_upper to lip_lower, 3D
  Eigen::Vector3f rot_min_deg{0, 0, 0}, rot_max_deg{0, 0, 0};  // yaw, pitch, roll
  Eigen::Vector3f trans_min_mm{0, 0, 0}, trans_max_mm{0, 0, 0};
  // Material points seen in two consecutive frames: how far they move
  // between them, scaled to a 1024 px texture at the sequence's fps.
  float step_median_px1024 = 0, step_p99_px1024 = 0;
  // ... and from frame 0, scaled to a 512 px texture.
  float from0_median_px512 = 0, from0_p95_px512 = 0;
};

struct Summary {
  int frames = 0;
  int min_vertices = 0, max_vertices = 0;
  int named_points = 0, material_points = 0;
  PerformanceStats stats;
  double seconds = 0.0;
};

// Writes the folder; files are written atomically. Throws hf::Error.
Summary generate(const std::filesystem::path& out_dir, const Options& options,
                 const Progress& progress = no_progress());

}  // namespace hf::synth
