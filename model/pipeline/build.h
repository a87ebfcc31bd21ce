#pragma once
// The whole model-building pipeline (issue 5, `heightface-cli build`, and the
// GUI's "Build model" from a background thread): read the scan folder, track
// the landmarks (or load a tracks file), build the coarse topology, encode
// every frame (streamed: one frame in memory at a time), PCA, write the model
// folder. Cancellable through the Progress's cancel flag (hf::Cancelled).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "model/core/progress.h"
#include "model/geom/coarse.h"
#include "model/geom/refine.h"
#include "model/geom/encode.h"
#include "model/pca/build.h"
#include "model/track/track.h"

namespace hf::pipeline {

struct BuildOptions {
  std::filesystem::path tracks_file;  // non-empty: load these tracks instead of tracking
  std::filesystem::path save_tracks;  // non-empty: write the tracks used here
  track::TrackOptions track;
  geom::TopologyOptions topology;     // image_size is the model's resolution R
  geom::EncodeOptions encode;         // its mask is set by the pipeline
  // Steiner vertices where the surface stands far off the coarse mesh
  // (model/geom/refine.h); max_vertices = 0 turns it off. Measured on
  // `refine_samples` frames spread over the sequence.
  geom::RefineOptions refine;
  int refine_samples = 5;
  pca::BuildOptions pca;
  // Texels outside the coarse mesh but within this many texels of it stay in
  // the model, so bilinear sampling at the face's border (LOD regeneration,
  // the GPU renderer) reads modelled heights, not zeros.
  int border_band_px = 2;
  // Memory the build may use, checked before any work starts
  // (model/pipeline/memory.h); 0: MemAvailable of /proc/meminfo.
  std::size_t available_memory_bytes = 0;
};

struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

struct BuildSummary {
  std::filesystem::path model_dir;
  int frames = 0, landmarks = 0, triangles = 0, image_size = 0, texels = 0;
  int steiner = 0;                     // coarse vertices added by the refinement
  float max_height_before_mm = 0, max_height_after_mm = 0;  // its effect (median |height|)
  int modes = 0, rank = 0;
  double variance_kept = 0.0;
  bool store_on_disk = false;
  std::vector<StageTime> times;
  double seconds = 0.0;
  double peak_rss_mib = 0.0;  // the process's peak resident memory so far
  double estimated_mib = 0.0; // the up-front memory estimate (model/pipeline/memory.h)
};

// The model's mask in mean-shape image space (R x R CV_8UC1, 255 = left out):
// texels farther than `band_px` from the coarse mesh (texel_map triangle -1),
// plus the carried scan mask (`carried`, may be empty).
cv::Mat model_mask(const geom::TexelMap& texel_map, const cv::Mat& carried, int band_px);

// Runs the pipeline on `scan_dir` and writes `model_dir`. An atlas or
// camera-rig folder is first converted to a cylindrical one in a temporary
// folder (hf::ingest::convert_to_cylindrical, stage "ingesting frames").
// Progress stages:
// "reading textures", "tracking", "topology", "encoding", "Gram matrix",
// "modes", "writing". Throws hf::Error (bad input) or hf::Cancelled.
BuildSummary build_model(const std::filesystem::path& scan_dir, const std::filesystem::path& model_dir,
                         const BuildOptions& options = {}, const Progress& progress = no_progress());

}  // namespace hf::pipeline
