#pragma once
// Evaluation of an appearance model (Davies' measures for statistical shape
// models, as used by Sidorov et al. 2007): compactness, generalisation
// (leave-one-out), specificity and reconstruction of the training frames.
// All of them are computed from the model's training Gram matrices
// (TrainingGram, saved as gram.bin): every training vector and every mode lies
// in the span of the centred training vectors, so each distance is a
// quadratic form in the N x N Grams and nothing of size D is touched again.
#include <cstdint>
#include <vector>

#include "model/core/progress.h"
#include "model/pca/appearance_model.h"

namespace hf::pca {

// RMS errors per block of the state vector, in physical units:
//   shape_mm   RMS 3D distance over the L coarse landmarks (aligned), mm
//   height_mm  RMS over the M unmasked texels, mm
//   texture    RMS over the 3M texel channels, intensity in [0, 1]
struct BlockError {
  double shape_mm = 0.0, height_mm = 0.0, texture = 0.0;
  // PSNR of the texture over the unmasked texels, peak 1: 20 log10(1 / texture).
  double texture_psnr_db() const;
};

struct EvalOptions {
  int max_modes = 30;      // curves for 1..max_modes modes (at most the data's rank)
  int samples = 200;       // specificity: random parameter vectors per mode count
  std::uint64_t seed = 1;  // specificity's random numbers
};

struct Evaluation {
  int num_frames = 0;
  std::vector<int> modes;           // 1..k_max
  std::vector<double> compactness;  // [k-1]: fraction of the total variance in the first k modes
  std::vector<BlockError> generalisation;  // leave-one-out: RMS over frames of the error of
                                           // reconstructing frame i by a model built without it
  std::vector<BlockError> specificity;     // mean over random samples b ~ N(0, eigenvalues) of the
                                           // distance to the nearest training frame (nearest by the
                                           // weighted distance)
  std::vector<BlockError>
      reconstruction;  // RMS over training frames of their k-mode reconstruction
                       // error against their encoded state vector
};

// Computes every curve. Needs the model's TrainingGram (hf::Error otherwise)
// and at least 3 frames for leave-one-out. Progress stage: "evaluating".
Evaluation evaluate(const AppearanceModel& model, const EvalOptions& options = {},
                    const Progress& progress = no_progress());

}  // namespace hf::pca
