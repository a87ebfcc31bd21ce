#pragma once
// How much of the true face the exported model covers (issue 14): each
// training frame regenerated exactly as `export --meshes` writes it (posed, at
// a level of detail), and every ground-truth material point visible in that
// frame (the generator's points.json) measured to it, point to surface (mm).
// A point counts as covered within `threshold_mm`. Points the model does not
// reach (below the chin, beside the ear) are far from every triangle, so the
// figure measures both the coverage of the coarse mesh and the accuracy of the
// surface on it.
#include <filesystem>
#include <vector>

#include "model/core/progress.h"
#include "model/pca/appearance_model.h"
#include "model/scan/ground_truth.h"

namespace hf::exports {

struct TruthCoverageOptions {
  int lod = 16;               // as export --meshes --lod 16
  int modes = -1;             // the first K modes (-1: all)
  float threshold_mm = 1.0f;  // a point within this of the surface is covered
  int frame_stride = 1;       // every n-th training frame
  // The clean surfaces (clean[j] for training frame j, pca::clean_surface_files):
  // when given, each frame's folded edges are counted on it too.
  std::vector<std::filesystem::path> clean;
};

struct FrameCoverage {
  int frame = 0;    // the scan frame (TrainingFrame::frame)
  int visible = 0;  // truth points visible in that frame
  int covered = 0;  // ... within threshold_mm of the model's surface
  double fraction() const { return visible ? static_cast<double>(covered) / visible : 1.0; }
  double median_mm = 0.0, p95_mm = 0.0;
  std::vector<int> uncovered;  // the visible points farther than threshold_mm (indices)
  // Folded edges (geom::folded_edges) of the frame's surface, and of its clean
  // surface (-1: not given): issue 17's "no more than the truth".
  int folded = 0, truth_folded = -1;
};

struct TruthCoverage {
  std::vector<FrameCoverage> frames;
  double worst_fraction = 1.0;  // the lowest frame's fraction
  int worst_frame = -1;         // its scan frame
  double mean_fraction = 0.0;
  double median_mm = 0.0, p95_mm = 0.0;               // over every measured point of every frame
  double mean_folded = 0.0, mean_truth_folded = 0.0;  // per frame (the truth's: where given)
  int worst_folded = 0, worst_folded_frame = -1;      // the most folded frame
  int frames_above_truth = 0;  // frames folding more than their clean surface
};

// Throws hf::Error when no training frame has visible truth points (points
// of another sequence, or a scan folder without ground truth).
TruthCoverage truth_coverage(const pca::AppearanceModel& model, const GroundTruthPoints& truth,
                             const TruthCoverageOptions& options = {},
                             const Progress& progress = no_progress());

}  // namespace hf::exports
