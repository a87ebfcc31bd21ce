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
#include "model/geom/encode.h"
#include "model/geom/refine.h"
#include "model/pca/build.h"
#include "model/track/track.h"

namespace hf::pipeline {

// The per-stage build cache (model/pipeline/cache.h).
enum class CacheMode {
  Use,  // read and write the cache: a rebuild redoes only what changed
  Off,  // neither read nor write it: everything is computed afresh
};

struct BuildOptions {
  std::filesystem::path tracks_file;  // non-empty: load these tracks instead of tracking
  std::filesystem::path save_tracks;  // non-empty: write the tracks used here
  track::TrackOptions track;
  geom::TopologyOptions topology;  // image_size is the model's resolution R
  geom::EncodeOptions encode;      // its mask is set by the pipeline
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
  CacheMode cache = CacheMode::Use;
  std::filesystem::path cache_dir;  // empty: MODEL_DIR.cache, beside the model folder
  // Topology kept from the cache while the fresh mean 2D shape stays within
  // this many texels of the cached one (see build_model).
  float topology_tolerance_px = 0.5f;
};

struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

struct BuildSummary {
  std::filesystem::path model_dir;
  int frames = 0, landmarks = 0, triangles = 0, image_size = 0, texels = 0;
  int steiner = 0;                  // coarse vertices added by the refinement
  bool steiner_from_cache = false;  // their weights came from the build cache
  int surface_flips = 0;            // coarse edges flipped to the face's Delaunay (flip_to_surface)
  // What an unfolding step did: the frames where it moved filled landmarks,
  // the triangle-frames it left folded, and those frames (ascending: where
  // to correct the landmarks).
  struct Unfolding {
    int frames_moved = 0, triangles_left = 0;
    std::vector<int> frames_left;
    void add(int frame, bool moved, int left) {
      frames_moved += moved;
      triangles_left += left;
      if (left > 0) frames_left.push_back(frame);
    }
  };
  // In the texture (geom::unfold_coarse_frame, every frame), and on the
  // lifted 3D triangles (geom::unfold_lifted_frame, then geom::unturn_in_3d;
  // frames encoded in this build only).
  Unfolding unfolded_2d, unfolded_3d;
  float max_height_before_mm = 0, max_height_after_mm = 0;  // its effect (median |height|)
  int modes = 0, rank = 0;
  double variance_kept = 0.0;
  bool store_on_disk = false;
  std::vector<StageTime> times;
  double seconds = 0.0;
  double peak_rss_mib = 0.0;  // the process's peak resident memory so far
  double estimated_mib =
      0.0;  // the up-front memory estimate (model/pipeline/memory.h): what the build adds
  double estimated_peak_rss_mib =
      0.0;  // the process's resident memory at the start + estimated_mib
  // The work done and the work the cache saved.
  bool tracked = false;  // the tracker ran (no tracks file, no cached tracks)
  bool tracks_from_cache = false;
  bool topology_from_cache = false;
  int frames_encoded = 0, frames_from_cache = 0;
  bool mask_edited = false;  // MODEL_DIR/mask_edited.png set the mask
  std::string cache_note;    // why the cache was not (fully) written, if so
};

// The model's mask in mean-shape image space (R x R CV_8UC1, 255 = left out):
// texels farther than `band_px` from the coarse mesh (texel_map triangle -1),
// plus the carried scan mask (`carried`, may be empty).
cv::Mat model_mask(const geom::TexelMap& texel_map, const cv::Mat& carried, int band_px);

// An edited mask (mask_edited.png, written by the app's mask editor in the
// mean-shape image of the model `old` it was painted on: R x R 8-bit, non-zero
// = masked) carried to the mean-shape image of `topology` through the coarse
// triangles (each texel of the new face is looked up at the same barycentric
// position of the same landmarks' triangle in the old image; texels of the old
// image outside its face count as unmasked). Returns R x R CV_8UC1, 255 =
// masked, inside the new face only. Throws hf::Error naming `file` when the
// image does not fit the old model or the landmarks differ in number.
cv::Mat carry_edited_mask(const cv::Mat& edited, const geom::CoarseTopology& old,
                          const geom::CoarseTopology& topology, const geom::TexelMap& texel_map,
                          const std::filesystem::path& file);

// Runs the pipeline on `scan_dir` and writes `model_dir`. An atlas or
// camera-rig folder is first converted to a cylindrical one in a temporary
// folder (hf::ingest::convert_to_cylindrical, stage "ingesting frames"; its
// files are new at every build, so the cache below finds nothing to reuse for
// such folders). Progress stages:
// "reading textures", "tracking", "topology", "encoding", "Gram matrix",
// "modes", "renderer data" (pca::prepare_masked_fill), "writing".
//
// Mask: mask.png of the scan folder (frame 0's texture space) carried to the
// mean shape, unless MODEL_DIR/mask_edited.png exists (the app's mask editor):
// that one then overrides it, carried from the previous model's mean-shape
// image (carry_edited_mask) and saved again in the new model folder, in the new
// model's space.
//
// Cache (options.cache, docs/model-format.md "Rebuilds"): tracks are reused
// while the textures, sequence.json, landmarks, mask.png and track options are
// unchanged; the coarse topology while the landmark names are the same and the
// fresh mean 2D shape is within options.topology_tolerance_px of the cached
// one (else it is rebuilt and every frame re-encoded); a frame's encoding while
// its mesh, texture, landmark pixels, the topology and the encode options are
// unchanged. The mask never invalidates an encoding (encoding does not use it):
// a mask edit re-selects the model's texels from the cached frames. Procrustes,
// PCA, the renderer data and the folder are always redone. Throws hf::Error (bad input) or
// hf::Cancelled.
BuildSummary build_model(const std::filesystem::path& scan_dir,
                         const std::filesystem::path& model_dir, const BuildOptions& options = {},
                         const Progress& progress = no_progress());

}  // namespace hf::pipeline
