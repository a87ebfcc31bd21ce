#pragma once
// Rigid (optionally similarity) alignment of coarse 3D shapes: Umeyama's
// closed-form least-squares Procrustes ("Least-squares estimation of
// transformation parameters between two point patterns", PAMI 1991) and its
// iterated, generalised form that aligns every frame to the evolving mean.
// The pose of each frame is kept apart from its expression (docs/design.md).
#include <Eigen/Core>
#include <vector>

#include "model/core/mesh.h"
#include "model/core/rigid.h"

namespace hf::pca {

// A frame's pose (x_frame = scale * R * x_model + t) and Umeyama's
// closed-form fit of one: model/core/rigid.h.
using hf::Pose;
using hf::Scaling;
using hf::umeyama;

struct AlignOptions {
  Scaling scaling = Scaling::Rigid;
  int max_iterations = 30;
  // Stops when the mean shape moves by less than this (RMS over landmarks, mm).
  double tolerance_mm = 1e-6;
};

struct Alignment {
  MatX3f mean;              // #L x 3 mean shape in model coordinates (mm), centred at the origin
  std::vector<Pose> poses;  // per frame: frame = pose.apply(aligned)
  std::vector<MatX3f> aligned;  // per frame: the shape in model coordinates
  int iterations = 0;
  double rms_mm = 0.0;  // RMS distance of the aligned shapes to the mean, mm
};

// Generalised Procrustes analysis: the mean starts as frame 0 centred at the
// origin; every frame is aligned to the mean (umeyama), the mean recomputed
// and itself aligned back onto the previous mean (rigid, and rescaled to its
// RMS size under Similarity) so the gauge cannot drift, until it stops moving.
// The model coordinates are therefore frame 0's orientation and scale, centred.
// shapes: N >= 1 shapes of #L x 3, equal L >= 3. Throws hf::Error otherwise.
Alignment align_shapes(const std::vector<MatX3f>& shapes, const AlignOptions& options = {});

}  // namespace hf::pca
