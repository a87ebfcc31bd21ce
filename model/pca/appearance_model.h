#pragma once
// The statistical appearance model of one face's motion (Sidorov et al. 2007,
// after Cootes and Edwards' Active Appearance Models): a training frame is the
// state vector f = {s, h, t}
//   s  3L  the coarse 3D shape, aligned to the mean by Procrustes (mm), [x0 y0 z0 x1 ...]
//   h  M   the height image over the M unmasked texels (mm)
//   t  3M  the shape-free texture over the same texels, BGR in [0, 1], [b0 g0 r0 b1 ...]
// and the model is its mean plus K modes from PCA of the block-weighted,
// centred vectors W (f - mean), W = diag(w_s I, w_h I, w_t I):
//   f(b) = mean + Phi b,   Phi = [Phi_s; Phi_h; Phi_t]  (physical units per unit b)
// where the weighted modes W Phi are orthonormal, so b = Phi^T W^2 (f - mean),
// and b_k has variance eigenvalues[k] over the training frames.
// The texels are those of the R x R mean-shape image space (docs/design.md) whose
// mask value is 0, in row-major order (index y * R + x), ascending.
#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/geom/encoded_frame.h"
#include "model/geom/mask.h"
#include "model/pca/procrustes.h"

namespace hf::pca {

// The model folder format this code writes and reads (docs/model-format.md).
inline constexpr int kModelFormatVersion = 1;

enum class BlockWeighting {
  EqualVariance,  // w_b = 1 / sqrt(total variance of block b): each block then has total variance 1
  Manual,         // the weights given in BuildOptions::weights
};

struct BlockWeights {
  double shape = 1.0, height = 1.0, texture = 1.0;
};

// One training frame as the model sees it.
struct TrainingFrame {
  int frame = 0;           // EncodedFrame::frame (position in the scan sequence)
  Pose pose;               // frame coordinates = pose.apply(model coordinates)
  Eigen::VectorXf params;  // K model parameters
  double residual = 0.0;   // |W (f - f(b))|^2: what the K modes leave unexplained (weighted units)
};

// Gram matrices of the centred, unweighted training vectors, one per block:
// shape(i, j) = (s_i - mean_s) . (s_j - mean_s), and so on. N x N each. They
// are all the evaluation (leave-one-out, specificity, reconstruction) needs.
struct TrainingGram {
  Eigen::MatrixXd shape, height, texture;
  int num_frames() const { return static_cast<int>(shape.rows()); }
  bool empty() const { return shape.size() == 0; }
};

// What a renderer needs at the masked texels (paper Figure 2), prepared once
// (pca::prepare_masked_fill, model/pca/masked_fill.h) when the model is built
// and stored in the model folder (masked_fill.bin), so opening a model does not
// redo it. For the mask `mask` (the model's when it was prepared):
//   texels      the T masked texels inside some geom::mask_regions region,
//               y * R + x, ascending
//   height      T x (K + 1): the harmonic fill (geom::harmonic_fill, region by
//               region, as geom::substitute_masked fills) of the mean height
//               image (column 0) and of mode k's height image (column k + 1), mm
//   texture     3T x (K + 1): the same for the textures, BGR interleaved
//   substitute  T x 5: the rest of geom::substitute_masked as a per-texel
//               affine map of the filled, synthesised values:
//               texture' = a * texture + (c_b, c_g, c_r), height' = height + offset;
//               columns (c_b, c_g, c_r, a, offset)
//   options     the SubstituteOptions `substitute` was evaluated with
// Empty (mask.empty()) when not prepared.
struct MaskedFill {
  cv::Mat mask;
  geom::SubstituteOptions options;
  std::vector<int> texels;
  Eigen::MatrixXf height, texture, substitute;

  bool empty() const { return mask.empty(); }
  int num_texels() const { return static_cast<int>(texels.size()); }
};

// Where a model was built from, as model.json's "source" records it
// (docs/model-format.md): the scan folder and the tracks file, each relative
// to the model folder where possible, else absolute; "" when not recorded
// (folders written before the record, or models not built from a folder).
// pipeline::model_sources resolves them.
struct BuildSource {
  std::string scan_dir;
  std::string tracks;

  bool empty() const { return scan_dir.empty() && tracks.empty(); }
};

struct AppearanceModel {
  geom::CoarseTopology topology;
  // L names of the coarse vertices (the tracked landmarks' names, then
  // "steiner N"); empty when the model was built without them.
  std::vector<std::string> landmark_names;
  cv::Mat mask;             // R x R CV_8UC1, 255 = left out of the model, 0 = modelled
  std::vector<int> texels;  // M unmasked texels, y * R + x, ascending (derived from mask)
  double fps = 30.0;
  Scaling scaling = Scaling::Rigid;
  BlockWeighting weighting = BlockWeighting::EqualVariance;
  BlockWeights weights;

  MatX3f mean_shape;                // L x 3, mm, model coordinates (centred)
  Eigen::VectorXf mean_height;      // M, mm
  Eigen::VectorXf mean_texture;     // 3M, BGR interleaved, [0, 1]
  Eigen::MatrixXf shape_modes;      // 3L x K, mm per unit parameter
  Eigen::MatrixXf height_modes;     // M x K, mm per unit parameter
  Eigen::MatrixXf texture_modes;    // 3M x K, per unit parameter
  Eigen::VectorXd eigenvalues;      // K: variance of each parameter over the training frames
  Eigen::VectorXd all_eigenvalues;  // every non-zero one (at most N - 1), for compactness
  Eigen::Vector3d block_variance = Eigen::Vector3d::Zero();  // unweighted total variance of s, h, t
  std::vector<TrainingFrame> frames;
  TrainingGram gram;       // empty when not kept
  MaskedFill masked_fill;  // empty when not prepared (computed on demand then)
  BuildSource source;      // where it was built from (may be empty)

  int num_modes() const { return static_cast<int>(eigenvalues.size()); }
  int num_landmarks() const { return static_cast<int>(mean_shape.rows()); }
  int num_texels() const { return static_cast<int>(texels.size()); }
  int image_size() const { return topology.image_size; }
  int num_frames() const { return static_cast<int>(frames.size()); }
};

// The unmasked texels of a CV_8UC1 mask (0 = modelled): y * R + x, ascending.
std::vector<int> unmasked_texels(const cv::Mat& mask);

// Scatters `channels` floats per texel (texel-major) into an R x R image of
// CV_32FC(channels); masked texels are `fill`.
cv::Mat texels_to_image(const float* values, int channels, const std::vector<int>& texels, int size,
                        float fill = 0.f);

// Gathers an image's unmasked texels into `out` (channels floats per texel).
// image: R x R CV_32FC(channels).
void image_to_texels(const cv::Mat& image, int channels, const std::vector<int>& texels,
                     float* out);

// A mode's height (M rows of height_modes column k) or texture as an image.
cv::Mat mode_height_image(const AppearanceModel& model, int k);
cv::Mat mode_texture_image(const AppearanceModel& model, int k);
cv::Mat mean_height_image(const AppearanceModel& model);
cv::Mat mean_texture_image(const AppearanceModel& model);

}  // namespace hf::pca
