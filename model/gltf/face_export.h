#pragma once
// Layer (b) of the exporter: from an AppearanceModel and a LodGrid to the
// plain structs of morph_mesh.h (issue 7).
//
// The regenerated mesh at parameters b is nonlinear in b (paper section 3.3):
//   X(b) = base(s(b)) + h(b) * n(s(b)),
// with s(b) the coarse shape (linear in b), h(b) the node heights (linear in
// b: bilinear samples of mean + sum b_k height_mode_k), base() the barycentric
// point on the coarse mesh and n() its interpolated, renormalised normal. glTF
// morph targets are linear, so each mode's target is the central difference
//   D_k = (X(+d_k e_k) - X(-d_k e_k)) / (2 d_k),   d_k = one standard deviation,
// the secant of the mode over +-1 sd, and the mean mesh X(0) is exact; or,
// by default when the model keeps its training frames, mean and targets are
// fitted by least squares to the exact regenerations of those frames (see
// linearise), so linear blending follows the performance itself.
// linearisation_error() reports how far X(0) + sum b_k D_k is from X(b).
//
// Masked texels (inner mouth, eyes) and texels outside the face have no
// model data; the exporter fills them by pull-push interpolation in the mean
// texture, the mean height and every mode's height (and texture, for colour
// morphs), so the surface and the colour continue smoothly across them (the
// fill is linear, so the filled modes still add up to the filled synthesis).
#include <string>
#include <vector>

#include "model/core/progress.h"
#include "model/geom/encoded_frame.h"
#include "model/gltf/morph_mesh.h"
#include "model/gltf/param_track.h"
#include "model/pca/appearance_model.h"

namespace hf::gltf {

enum class AnimationSource { None, Training, Track };

struct FaceExportOptions {
  int lod = 8;                  // LodGrid level, 1..64 subdivisions per coarse edge
  int modes = -1;               // the first K modes (-1: all the model has)
  float range_sd = 3.0f;        // each target spans +-range_sd standard deviations ...
  bool cover_animation = true;  // ... widened to the animation's parameters
  WeightMapping mapping = WeightMapping::ShiftToLower;
  bool color_morphs = false;  // COLOR_0 deltas from the texture modes
  AnimationSource animation = AnimationSource::Training;
  // Mean and targets fitted by least squares to the exact regeneration of the
  // model's training frames (see linearise), when it keeps more frames than
  // the export has modes; false: the central differences alone.
  bool fit_training = true;
};

// The model's parameters and pose over time, in model units (b_k).
struct ParamSequence {
  std::vector<float> times;      // seconds
  Eigen::MatrixXf params;        // N x K
  std::vector<pca::Pose> poses;  // N, or empty: no pose
};

// The training performance: frames in order, times frame / fps, their
// parameters (first K) and poses. Throws hf::Error when the model has none.
ParamSequence training_sequence(const pca::AppearanceModel& model, int modes);
// A parameter track converted to model units and K modes (missing modes are
// 0; extra modes are dropped, with a warning appended to `warnings`).
ParamSequence track_sequence(const pca::AppearanceModel& model, const ParamTrack& track, int modes,
                             std::vector<std::string>* warnings = nullptr);

// The filled mean-shape images the export samples (see the header comment).
struct FilledImages {
  cv::Mat mean_texture;                // R x R CV_32FC3 BGR [0, 1]
  cv::Mat mean_height;                 // R x R CV_32FC1 mm
  std::vector<cv::Mat> height_modes;   // K, mm per unit b_k
  std::vector<cv::Mat> texture_modes;  // K (only with colour morphs)
};
FilledImages fill_model_images(const pca::AppearanceModel& model, int modes, bool textures);

// The exactly regenerated vertex positions (#P x 3 mm, model coordinates) at
// parameters `params` (K).
MatX3f regenerate_positions(const pca::AppearanceModel& model, const geom::LodGrid& grid,
                            const FilledImages& images, const Eigen::VectorXf& params);

// The model linearised at a LOD (see the header comment): mean = X(0),
// modes D_k, ranges +-range_sd sd (widened to `cover` when given), target
// names "mode_1".., the filled mean texture, and with colour morphs the
// per-vertex colour factors (linear light, relative to the mean texture).
// With `fit` (N x K parameters, model units, N > K: the training frames) the
// mean and modes are instead the least-squares fit of M + sum_k b_k D_k to
// the exact regenerations X(b_i) of those frames, with a small ridge (1e-3
// per sd) toward the central differences for modes the frames hardly move:
// linear blending then reproduces the performance the model was built from
// as closely as a linear model can, instead of being exact at b = 0 only.
LinearFace linearise(const pca::AppearanceModel& model, const geom::LodGrid& grid,
                     const FilledImages& images, const FaceExportOptions& options,
                     const Eigen::MatrixXf* cover = nullptr, const Eigen::MatrixXf* fit = nullptr);

struct LinearityReport {
  int samples = 0;
  double max_mm = 0.0;         // largest vertex distance between linear and exact
  double rms_mm = 0.0;         // RMS over vertices and samples
  double max_params_sd = 0.0;  // the largest |b_k| / sd_k among the samples
};
// Linear (face.mean + sum b_k face.modes[k]) against exact regeneration at
// each row of `params` (N x K, model units).
LinearityReport linearisation_error(const pca::AppearanceModel& model, const geom::LodGrid& grid,
                                    const FilledImages& images, const LinearFace& face,
                                    const Eigen::MatrixXf& params);

// The glTF animation of a sequence: weights through to_weights, the pose as
// the head's translation, rotation and (when not all 1) scale.
Animation to_animation(const LinearFace& face, WeightMapping mapping, const ParamSequence& seq,
                       const std::string& name = "performance");

// Everything `heightface-cli export` writes, in memory.
struct FaceExport {
  Asset asset;
  LinearFace face;
  LinearityReport linearity;  // over the animation's frames (or none)
  std::vector<std::string> warnings;
  int lod = 0, vertices = 0, triangles = 0, modes = 0;
};
FaceExport build_face_export(const pca::AppearanceModel& model, const FaceExportOptions& options,
                             const ParamTrack* track = nullptr,
                             const Progress& progress = no_progress());

}  // namespace hf::gltf
