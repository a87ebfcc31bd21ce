#pragma once
// Projection of an encoded frame onto the model (parameters + pose) and
// synthesis of a frame from parameters, on the CPU. The engine's GPU synthesis
// evaluates the same sums (mean + sum_k b_k mode_k) over the same images.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "model/pca/appearance_model.h"

namespace hf::pca {

struct Projection {
  Pose pose;               // frame coordinates = pose.apply(model coordinates)
  Eigen::VectorXf params;  // the model's K parameters (or fewer, see project())
  double residual = 0.0;   // |W (f - f(b))|^2 over the unmasked texels, weighted units
};

// Projects an encoded frame: its coarse shape3d is aligned to the mean shape
// (Umeyama, the model's scaling) to give the pose, and the aligned state
// vector f is projected, b = Phi^T W^2 (f - mean) (least squares, since W Phi
// is orthonormal). `modes` < 0 uses all K modes, else the first `modes`.
// The frame must match the model's landmark count and image size (hf::Error).
Projection project(const AppearanceModel& model, const geom::EncodedFrame& frame, int modes = -1);

struct Synthesis {
  MatX3f shape3d;   // L x 3 coarse shape, mm (model coordinates, or the pose's when given)
  cv::Mat height;   // R x R CV_32FC1, mm; 0 at masked texels
  cv::Mat texture;  // R x R CV_32FC3 BGR; 0 at masked texels (values not clamped)
};

// f(b) = mean + Phi b with b's first params.size() entries (at most K); the
// shape is mapped through `pose` when given.
Synthesis synthesize(const AppearanceModel& model, const Eigen::VectorXf& params,
                     const Pose* pose = nullptr);

// Synthesis of the state vector blocks only (texel vectors, no images).
Eigen::VectorXf synthesize_shape(const AppearanceModel& model,
                                 const Eigen::VectorXf& params);  // 3L
Eigen::VectorXf synthesize_height(const AppearanceModel& model,
                                  const Eigen::VectorXf& params);  // M
Eigen::VectorXf synthesize_texture(const AppearanceModel& model,
                                   const Eigen::VectorXf& params);  // 3M

}  // namespace hf::pca
