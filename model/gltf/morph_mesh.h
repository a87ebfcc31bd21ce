#pragma once
// The plain data the glTF writer takes (layer (a) of the exporter): a base mesh
// with K morph targets, a base colour texture and an animation. Nothing here
// knows about PCA models or LOD grids: model/gltf/face_export.h turns an
// AppearanceModel into a LinearFace, and this file turns a LinearFace into a
// MorphMesh whose weights all lie in [0, 1].
//
// Conventions of every struct below:
//   - positions in millimetres, y up, the subject looking toward +z (the scan
//     frame's convention); the writer scales the scene to glTF's metres with a
//     root node, so the numbers in the file's buffers stay millimetres;
//   - UVs in glTF's convention: (0, 0) is the top-left corner of the image,
//     v grows downward (the same as texture pixels / image size);
//   - colours are linear RGB factors that multiply the base colour texture
//     (glTF's COLOR_0 semantics), not absolute colours;
//   - triangles are counter-clockwise seen from outside (from +z for a face).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/core/mesh.h"

namespace hf::gltf {

// One morph target: per-vertex deltas added to the base mesh, times its weight.
//   d_position  #V x 3 mm
//   d_normal    #V x 3 (unit-normal differences), or empty: no NORMAL delta
//   d_color     #V x 3 linear RGB factor differences, or empty: no COLOR_0 delta
// Within one MorphMesh every target has the same set of attributes (glTF
// requires it); the writer checks.
struct MorphTarget {
  std::string name;
  MatX3f d_position;
  MatX3f d_normal;
  MatX3f d_color;
};

// A triangle mesh with morph targets, as one glTF mesh with one primitive.
//   positions  #V x 3 mm
//   normals    #V x 3 unit vectors
//   uvs        #V x 2 glTF convention (may be empty: no TEXCOORD_0, no texture)
//   colors     #V x 3 COLOR_0 factors, or empty
//   triangles  #F x 3 indices into the vertices
//   targets    K morph targets, names written to mesh.extras.targetNames
//   default_weights  K weights a viewer shows without animation (glTF mesh.weights)
//   base_color CV_8UC3 BGR, CV_8UC4 BGRA, or CV_32FC3 BGR in [0, 1]: embedded as PNG;
//              empty: no texture (a plain skin-coloured material)
struct MorphMesh {
  std::string name = "face";
  MatX3f positions;
  MatX3f normals;
  MatX2f uvs;
  MatX3f colors;
  MatX3i triangles;
  std::vector<MorphTarget> targets;
  std::vector<float> default_weights;
  cv::Mat base_color;

  int num_vertices() const { return static_cast<int>(positions.rows()); }
  int num_targets() const { return static_cast<int>(targets.size()); }
};

// A performance: morph weights and the head's rigid pose over time, sampled
// at the same instants and interpolated linearly (slerp for the rotation).
//   times        #N seconds, strictly increasing, times[0] >= 0
//   weights      #N x K, or empty: no weights channel
//   translation  #N x 3 mm, or empty: no translation channel
//   rotation     #N unit quaternions, or empty: no rotation channel
//   scale        #N uniform scales, or empty: no scale channel
// The pose moves the whole face: x_world = s R x + t (x in the mesh's frame).
struct Animation {
  std::string name = "performance";
  std::vector<float> times;
  Eigen::MatrixXf weights;
  MatX3f translation;
  std::vector<Eigen::Quaternionf> rotation;
  std::vector<float> scale;

  int num_frames() const { return static_cast<int>(times.size()); }
  float duration() const { return times.empty() ? 0.0f : times.back(); }
};

// What one glTF file holds: the mesh and zero or more animations.
struct Asset {
  MorphMesh mesh;
  std::vector<Animation> animations;
};

// ---------------------------------------------------------------------------
// From a signed linear model to [0, 1] weights.

// A face as a linear model at one level of detail, the form a PCA model takes
// once its modes are evaluated on the LOD grid:
//   X(p) = mean + sum_k p_k modes[k]        (#V x 3 mm)
//   C(p) = mean_color + sum_k p_k color_modes[k]   (optional, #V x 3)
//   mean        #V x 3 mm
//   uvs         #V x 2 glTF convention
//   triangles   #F x 3
//   modes       K of #V x 3, mm per unit of parameter k
//   names       K target names (empty: "mode_1", "mode_2", ...)
//   lower/upper K, the range of parameter k the export must reach (lower < upper)
//   mean_color, color_modes: optional COLOR_0 factors (both empty or both set)
//   texture     the base colour image (see MorphMesh::base_color)
struct LinearFace {
  MatX3f mean;
  MatX2f uvs;
  MatX3i triangles;
  std::vector<MatX3f> modes;
  std::vector<std::string> names;
  Eigen::VectorXf lower, upper;
  MatX3f mean_color;
  std::vector<MatX3f> color_modes;
  cv::Mat texture;

  int num_modes() const { return static_cast<int>(modes.size()); }
};

// How signed parameters become glTF weights, which several importers (Blender,
// Godot) clamp to [0, 1].
//   ShiftToLower: one target per mode. The base mesh is the model at
//     p = lower (every mode at its lower limit); target k spans the mode's
//     range, (upper_k - lower_k) modes[k]; weight w_k = (p_k - lower_k) /
//     (upper_k - lower_k). The mean face is w_k = -lower_k / (upper_k - lower_k).
//   SplitSigned: two targets per mode, "<name>+" = upper_k modes[k] and
//     "<name>-" = lower_k modes[k] on the mean face; w+ = max(p_k, 0) / upper_k,
//     w- = max(-p_k, 0) / -lower_k (needs lower_k < 0 < upper_k).
enum class WeightMapping { ShiftToLower, SplitSigned };

// Builds the MorphMesh of `face`: base positions and normals, one or two
// targets per mode with POSITION and NORMAL deltas (and COLOR_0 deltas when
// the face has colours). Normals are linearised at the mean face (area-
// weighted vertex normals; central differences of each mode, over a sixth of
// its range), so base + sum w_k dn_k is the mean's normals plus their first-
// order change; engines renormalise.
// default_weights are the mean face's weights. Colour factors: glTF clamps a
// base COLOR_0 to [0, 1], so when the base factors exceed 1 they (and the
// colour deltas) are divided by their maximum s and the texture is brightened
// by s in linear light (saturating where it cannot). Throws hf::Error when shapes
// disagree or a range is empty.
MorphMesh to_morph_mesh(const LinearFace& face, WeightMapping mapping);

// The weights (K, or 2K for SplitSigned, in target order) that show the
// parameters `params` (K); parameters outside [lower, upper] are clamped.
Eigen::VectorXf to_weights(const LinearFace& face, WeightMapping mapping,
                           const Eigen::VectorXf& params);

// The linear synthesis X(p) of `face` (#V x 3 mm).
MatX3f linear_positions(const LinearFace& face, const Eigen::VectorXf& params);

// The positions (#V x 3 mm) the morph targets give at `weights` (K):
// positions + sum_k weights_k targets[k].d_position.
MatX3f morphed_positions(const MorphMesh& mesh, const Eigen::VectorXf& weights);

// hf::vertex_normals (model/core/mesh.h) with +z where that gives none (a
// vertex on no triangle, or only on degenerate ones): glTF wants unit normals.
MatX3f vertex_normals(const MatX3f& positions, const MatX3i& triangles);

}  // namespace hf::gltf
