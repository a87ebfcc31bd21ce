#pragma once
// Local controls: the model's K modes rotated so that each moves one region of
// the face (jaw, lips, a brow, an eye, a cheek) instead of several at once.
//
// The modes in standard deviations, z_k = b_k / sqrt(eigenvalues[k]), are
// uncorrelated with unit variance over the training frames. The controls are
// y = Q^T z for a K x K orthogonal Q (so z = Q y): they are uncorrelated with
// unit variance too, span exactly what the K modes span (K controls reproduce
// every training frame exactly as well as K modes), and control i moves the
// face by
//   sum_k Q(k, i) sqrt(eigenvalues[k]) mode_k   per unit (one standard deviation).
// Q is the orthomax (varimax for gamma = 1; Kaiser 1958) rotation of the
// modes' surface displacement fields, grouped per surface point: each mode's
// coarse-shape displacement interpolated over the face plus its height along
// the coarse normal, sampled on a grid of the mean-shape image, each sample
// weighted by the 3D area it stands for. The texture follows the rotation but
// does not steer it.
//
// Locality of a displacement field: the fraction of its area-weighted energy
// (sum over samples of area * |d|^2) inside the `area_fraction` (25 %) of the
// face's area where its energy density |d|^2 is highest. A field spread evenly
// over the face scores 0.25, one confined to a quarter of the face scores 1.
//
// Each control is named after the face region holding most of its energy
// ("brows", "eyes", "cheeks" when both sides share it; "detail" when it carries
// under 0.1 % of the modes' displacement variance: scanner noise and small
// corrections no rotation makes local). The
// regions are the Voronoi cells, in the mean-shape image, of anchors placed
// from the model's landmark names (AppearanceModel::landmark_names: brow_*,
// eye_*, nose_*, mouth_*, lip_*, chin, as the synthetic scanner and
// landmarks.json name them) or, for a model without names, at fixed
// fractions of the face's bounding box in the image (a frontal face, the
// subject's left on the image's right). Left and right are the subject's.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/pca/appearance_model.h"

namespace hf::pca {

enum class FaceRegion {
  Jaw,
  Lips,
  RightCheek,
  LeftCheek,
  Nose,
  RightEye,
  LeftEye,
  RightBrow,
  LeftBrow,
  Forehead
};
inline constexpr int kNumFaceRegions = 10;
// "jaw", "lips", "right cheek", ..., "forehead".
const char* region_name(FaceRegion region);

struct LocalControlOptions {
  double gamma = 1.0;         // orthomax family: 1 varimax, 0 quartimax
  int max_iterations = 1000;  // rotation iterations (fixed cap: deterministic)
  double tolerance = 1e-10;   // stop when the criterion grows by less than this, relatively
  int max_samples = 6000;  // surface samples: the texel grid's stride is chosen to stay under this
  double area_fraction = 0.25;  // locality: the share of the face's area the energy is measured in
  double local_threshold =
      0.9;  // a field counts as local at this locality (LocalControls::num_local)
  double detail_share = 1e-3;  // controls with less of the energy are "detail N", listed last
};

struct LocalControl {
  std::string name;  // the region's name, numbered when several controls share it ("lips 2")
  FaceRegion region = FaceRegion::Jaw;  // with both_sides: the right one of the pair
  bool both_sides = false;              // both cheeks, eyes or brows ("cheeks", "eyes", "brows")
  bool detail = false;      // less than detail_share of the energy (noise, small corrections)
  double region_share = 0;  // fraction of its energy inside its region
  double locality = 0;      // fraction of its energy in the densest area_fraction of the face
  double energy_share = 0;  // its share of the K modes' surface displacement variance
  double rms_mm = 0;        // RMS displacement over the face at one standard deviation, mm
  Eigen::Vector2f centre_img =
      Eigen::Vector2f::Zero();  // energy-weighted centre, mean-shape image texels
};

struct LocalControls {
  // K x K orthogonal: mode_sd = rotation * control_sd, control_sd = rotation^T * mode_sd.
  // Column i is control i, in the order of `controls`.
  Eigen::MatrixXd rotation;
  // K, ordered by region (jaw first, forehead last; both sides before each
  // side), then by energy; the detail controls last.
  std::vector<LocalControl> controls;
  int num_local = 0;                  // controls with locality >= local_threshold
  double energy_local = 0;            // their share of the displacement variance
  double energy_local_modes = 0;      // the same for the modes
  std::vector<double> mode_locality;  // K: the same locality figure of each mode, for comparison
  double mean_locality_modes = 0, mean_locality_controls = 0;  // energy-weighted means
  // Reconstruction of the training frames: mean over frames of the weighted
  // residual |W (f - f(b))|^2 (AppearanceModel's units) with the K modes'
  // parameters, and with the parameters converted to controls and back.
  double residual_modes = 0, residual_controls = 0;
  int samples = 0;           // surface samples used
  double face_area_mm2 = 0;  // the modelled face's area (mean shape)
  int iterations = 0;
  bool converged = false;
  bool named_from_landmarks = false;  // anchors from landmark names (else from the bounding box)
  double seconds = 0;                 // time taken to compute them

  int num_controls() const { return static_cast<int>(controls.size()); }
};

// Computes the rotation, names and figures from a loaded model (shape and
// height modes needed; the texture is not read). Deterministic: starts from
// the identity, fixed iteration cap, no randomness. Throws hf::Error when the
// model has no modes or no face samples.
LocalControls compute_local_controls(const AppearanceModel& model,
                                     const LocalControlOptions& options = {});

// Conversions between the model's parameters b (K, as TrainingFrame::params and
// synthesize() take them) and control values in standard deviations (K).
// Both take and return K entries (hf::Error otherwise).
Eigen::VectorXf params_from_controls(const AppearanceModel& model, const LocalControls& controls,
                                     const Eigen::VectorXf& control_sd);
Eigen::VectorXf controls_from_params(const AppearanceModel& model, const LocalControls& controls,
                                     const Eigen::VectorXf& params);

// Mode parameters in standard deviations (the GUI's sliders, the keyframe
// file's "sd" units) from control values in standard deviations, and back.
Eigen::VectorXf mode_sd_from_controls(const LocalControls& controls,
                                      const Eigen::VectorXf& control_sd);
Eigen::VectorXf controls_from_mode_sd(const LocalControls& controls,
                                      const Eigen::VectorXf& mode_sd);

// The surface displacement of a control per standard deviation as an R x R
// CV_32FC1 image of |d| (mm) over the mean-shape image, 0 off the face. For
// pictures (tests/bench, docs).
cv::Mat control_magnitude_image(const AppearanceModel& model, const LocalControls& controls, int i);

// A grid of every control's magnitude image over the mean texture (grey),
// each tile coloured from 0 (texture only) to the tile's own maximum (red),
// labelled with its name, locality and RMS displacement; `tile` px square.
// The first `count` controls (< 0: all). CV_8UC3 BGR.
cv::Mat local_controls_picture(const AppearanceModel& model, const LocalControls& controls,
                               int tile = 256, int columns = 6, int count = -1);

}  // namespace hf::pca
