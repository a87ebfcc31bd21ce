#pragma once
// The oracle for the geometric error (issue 5): PCA of the true dense
// correspondences a generator knows (ground_truth/points.json xyz), aligned
// the same way as the model's coarse shapes (Procrustes), reconstructing
// every frame's true points with k modes. The model's own error against the
// clean surfaces divided by this one says how much of the error is the
// pipeline's (tracking, coarse mesh, heights) rather than the number of modes.
#include <vector>

#include "model/pca/procrustes.h"
#include "model/scan/ground_truth.h"

namespace hf::pca {

struct OracleError {
  int modes = 0;
  double rms_mm = 0.0;  // RMS over frames and points of |reconstruction - truth|, mm (aligned)
};

// Uses the points visible in every frame. Throws hf::Error with fewer than 3
// such points or fewer than 2 frames.
std::vector<OracleError> oracle_point_errors(const GroundTruthPoints& gt,
                                             const std::vector<int>& modes,
                                             Scaling scaling = Scaling::Rigid);

}  // namespace hf::pca
