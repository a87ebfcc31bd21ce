#pragma once
// Reconstruction error of the training frames against clean surfaces (the
// generator's ground_truth/frame_NNNN_clean.obj): each frame is synthesised
// from its first k model parameters, posed, regenerated at an LOD level
// (geom::regenerate_mesh over the shared LodGrid) and every regenerated vertex
// is measured to the clean surface (point to triangle, mm; the closest-point
// query of geom::ScanRayCaster). Vertices whose
// texel is masked (eyes, inner mouth: substituted, not modelled) are skipped.
#include <filesystem>
#include <vector>

#include "model/core/mesh.h"
#include "model/core/progress.h"
#include "model/pca/appearance_model.h"

namespace hf::pca {

struct SurfaceError {
  int modes = 0;
  double rms_mm = 0.0, mean_mm = 0.0, p95_mm = 0.0, max_mm = 0.0;
  long points = 0;
  // Where the largest error is: its training frame's scan frame
  // (TrainingFrame::frame) and the regenerated vertex (mm, posed as the scan).
  int worst_frame = -1;
  Eigen::Vector3f worst_at = Eigen::Vector3f::Zero();
};

struct SurfaceEvalOptions {
  int lod_level = 8;       // subdivisions per coarse edge
  std::vector<int> modes;  // numbers of modes to measure; empty: the model's K
  int frame_stride = 1;    // measure every n-th training frame
};

// The clean surfaces of a scan folder's ground truth, in frame order
// (ground_truth/frame_*_clean.obj sorted by number); empty when there are none.
std::vector<std::filesystem::path> clean_surface_files(const std::filesystem::path& scan_dir);

// Errors for each entry of options.modes, over the training frames whose clean
// surface is given (clean[i] for training frame i; frames past the list are
// skipped). Throws hf::Error when no frame can be measured.
std::vector<SurfaceError> surface_errors(const AppearanceModel& model,
                                         const std::vector<std::filesystem::path>& clean,
                                         const SurfaceEvalOptions& options = {},
                                         const Progress& progress = no_progress());

}  // namespace hf::pca
