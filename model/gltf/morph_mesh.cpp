#include "model/gltf/morph_mesh.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "model/core/error.h"

namespace hf::gltf {
namespace {

void check_face(const LinearFace& f, WeightMapping mapping) {
  const auto V = f.mean.rows();
  const int K = f.num_modes();
  if (V == 0)
    throw Error(
        "glTF export: the face has no vertices; choose a level of detail >= 0 of a model that has "
        "a mesh");
  if (f.uvs.rows() != 0 && f.uvs.rows() != V)
    throw Error("glTF export: the face has " + std::to_string(V) + " vertices but " +
                std::to_string(f.uvs.rows()) + " UVs");
  if (f.triangles.size() > 0 && (f.triangles.minCoeff() < 0 || f.triangles.maxCoeff() >= V))
    throw Error("glTF export: a triangle indexes a vertex outside the face's " + std::to_string(V) +
                " vertices");
  if (f.lower.size() != K || f.upper.size() != K)
    throw Error("glTF export: the face has " + std::to_string(K) + " modes but " +
                std::to_string(f.lower.size()) + " lower and " + std::to_string(f.upper.size()) +
                " upper limits");
  if (!f.names.empty() && static_cast<int>(f.names.size()) != K)
    throw Error("glTF export: the face has " + std::to_string(K) + " modes but " +
                std::to_string(f.names.size()) + " names");
  for (int k = 0; k < K; ++k) {
    if (f.modes[k].rows() != V)
      throw Error("glTF export: mode " + std::to_string(k + 1) + " has " +
                  std::to_string(f.modes[k].rows()) + " vertices, the mean " + std::to_string(V));
    if (!(f.upper[k] > f.lower[k]) || !std::isfinite(f.lower[k]) || !std::isfinite(f.upper[k]))
      throw Error("glTF export: mode " + std::to_string(k + 1) + " has an empty range [" +
                  std::to_string(f.lower[k]) + ", " + std::to_string(f.upper[k]) +
                  "]; give it a positive standard deviation");
    if (mapping == WeightMapping::SplitSigned && !(f.lower[k] < 0 && f.upper[k] > 0))
      throw Error("glTF export: --split-signed needs every mode's range to contain 0, mode " +
                  std::to_string(k + 1) + " has [" + std::to_string(f.lower[k]) + ", " +
                  std::to_string(f.upper[k]) + "]");
  }
  const bool colors = f.mean_color.rows() > 0;
  if (colors && f.mean_color.rows() != V)
    throw Error("glTF export: the face has " + std::to_string(V) + " vertices but " +
                std::to_string(f.mean_color.rows()) + " colours");
  if (colors != !f.color_modes.empty() || (colors && static_cast<int>(f.color_modes.size()) != K))
    throw Error("glTF export: colour morphs need a mean colour and one colour mode per shape mode");
  for (const auto& c : f.color_modes)
    if (c.rows() != V) throw Error("glTF export: a colour mode has the wrong number of vertices");
}

std::string mode_name(const LinearFace& f, int k) {
  return f.names.empty() ? "mode_" + std::to_string(k + 1) : f.names[k];
}

// dn[k]: the change of the vertex normals per unit of mode k.
MorphTarget make_target(const LinearFace& f, const std::vector<MatX3f>& dn, int k, float scale,
                        std::string name) {
  MorphTarget t;
  t.name = std::move(name);
  t.d_position = f.modes[k] * scale;
  t.d_normal = dn[k] * scale;
  if (!f.color_modes.empty()) t.d_color = f.color_modes[k] * scale;
  return t;
}

// The normals are linearised at the mean face, where the shape is tame:
// normals(mean + p) ~ n0 + sum_k p_k dn[k], dn[k] the central difference over
// a sixth of the mode's range (one sd at the default +-3 sd). Taken at the
// base of ShiftToLower instead (every mode at its lower limit, a face that
// folds over itself), the differences were noise: flaps of random normals at
// the lips and nostrils in every engine's shading.
void linearise_normals(const LinearFace& f, MatX3f* n0, std::vector<MatX3f>* dn) {
  *n0 = vertex_normals(f.mean, f.triangles);
  const int K = f.num_modes();
  dn->assign(K, MatX3f());
  tbb::parallel_for(0, K, [&](int k) {
    float h = (f.upper[k] - f.lower[k]) / 6.0f;
    if (!(h > 0)) h = 1.0f;
    (*dn)[k] = (vertex_normals(f.mean + h * f.modes[k], f.triangles) -
                vertex_normals(f.mean - h * f.modes[k], f.triangles)) /
               (2.0f * h);
  });
}

// glTF clamps a base COLOR_0 to [0, 1], and the factors at the lower limits
// may exceed 1. Divides the factors by s = max(1, largest factor) and
// multiplies the texture by s (in linear light, where glTF multiplies), so
// the product stays the same except where the brightened texture saturates.
// Returns s; the caller divides the targets' colour deltas by it.
float fit_colors(MorphMesh& m) {
  if (m.colors.rows() == 0) return 1.0f;
  const float s = std::max(1.0f, m.colors.maxCoeff());
  m.colors = (m.colors / s).cwiseMax(0.0f).cwiseMin(1.0f);
  if (s > 1.0f && !m.base_color.empty()) {
    cv::Mat f;
    const double unit = m.base_color.depth() == CV_8U    ? 255.0
                        : m.base_color.depth() == CV_16U ? 65535.0
                                                         : 1.0;
    m.base_color.convertTo(f, CV_32F, 1.0 / unit);
    auto lin = [](float c) {
      return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
    };
    auto srgb = [](float c) {
      return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
    };
    const int ch = f.channels();
    for (int r = 0; r < f.rows; ++r) {
      float* p = f.ptr<float>(r);
      for (int c = 0; c < f.cols; ++c)
        for (int k = 0; k < std::min(ch, 3); ++k)  // alpha stays
          p[c * ch + k] = srgb(std::min(1.0f, lin(p[c * ch + k]) * s));
    }
    cv::Mat out;  // a new buffer: m.base_color shares the caller's pixels
    f.convertTo(out, m.base_color.depth(), unit);
    m.base_color = out;
  }
  return s;
}

}  // namespace

MatX3f vertex_normals(const MatX3f& positions, const MatX3i& triangles) {
  MatX3f n = hf::vertex_normals(positions, triangles);
  for (Eigen::Index v = 0; v < n.rows(); ++v)
    if (n.row(v).isZero(0)) n.row(v) = Eigen::RowVector3f(0, 0, 1);
  return n;
}

MatX3f linear_positions(const LinearFace& face, const Eigen::VectorXf& params) {
  if (params.size() != face.num_modes())
    throw Error("glTF export: " + std::to_string(params.size()) + " parameters for " +
                std::to_string(face.num_modes()) + " modes");
  MatX3f x = face.mean;
  for (int k = 0; k < face.num_modes(); ++k) x += params[k] * face.modes[k];
  return x;
}

MatX3f morphed_positions(const MorphMesh& mesh, const Eigen::VectorXf& weights) {
  if (weights.size() != mesh.num_targets())
    throw Error("glTF export: " + std::to_string(weights.size()) + " weights for " +
                std::to_string(mesh.num_targets()) + " morph targets");
  MatX3f x = mesh.positions;
  for (int k = 0; k < mesh.num_targets(); ++k) x += weights[k] * mesh.targets[k].d_position;
  return x;
}

MorphMesh to_morph_mesh(const LinearFace& face, WeightMapping mapping) {
  check_face(face, mapping);
  const int K = face.num_modes();
  MorphMesh m;
  m.uvs = face.uvs;
  m.triangles = face.triangles;
  m.base_color = face.texture;
  if (mapping == WeightMapping::ShiftToLower) {
    m.positions = linear_positions(face, face.lower);
    if (!face.color_modes.empty()) {
      m.colors = face.mean_color;
      for (int k = 0; k < K; ++k) m.colors += face.lower[k] * face.color_modes[k];
    }
  } else {
    m.positions = face.mean;
    m.colors = face.mean_color;
  }
  std::vector<MatX3f> dn;
  linearise_normals(face, &m.normals, &dn);
  if (mapping == WeightMapping::ShiftToLower) {
    // The linearised normals at the lower limits, n; glTF wants a unit base
    // normal, so each vertex's base and deltas are divided by |n| (the same
    // directions at every weight: engines renormalise), at most by 10.
    for (int k = 0; k < K; ++k) m.normals += face.lower[k] * dn[k];
    Eigen::VectorXf inv(m.normals.rows());
    for (Eigen::Index v = 0; v < m.normals.rows(); ++v) {
      const float len = m.normals.row(v).norm();
      inv[v] = 1.0f / std::max(len, 0.1f);
      m.normals.row(v) = len > 0 ? Eigen::RowVector3f(m.normals.row(v) / len)
                                 : Eigen::RowVector3f(0.0f, 0.0f, 1.0f);
    }
    for (MatX3f& d : dn) d = d.array().colwise() * inv.array();
  }
  const float color_scale = fit_colors(m);
  for (int k = 0; k < K; ++k) {
    if (mapping == WeightMapping::ShiftToLower) {
      m.targets.push_back(
          make_target(face, dn, k, face.upper[k] - face.lower[k], mode_name(face, k)));
    } else {
      m.targets.push_back(make_target(face, dn, k, face.upper[k], mode_name(face, k) + "+"));
      m.targets.push_back(make_target(face, dn, k, face.lower[k], mode_name(face, k) + "-"));
    }
  }
  if (color_scale != 1.0f)
    for (auto& t : m.targets) t.d_color /= color_scale;
  const Eigen::VectorXf w0 = to_weights(face, mapping, Eigen::VectorXf::Zero(K));
  m.default_weights.assign(w0.data(), w0.data() + w0.size());
  return m;
}

Eigen::VectorXf to_weights(const LinearFace& face, WeightMapping mapping,
                           const Eigen::VectorXf& params) {
  const int K = face.num_modes();
  if (params.size() != K)
    throw Error("glTF export: " + std::to_string(params.size()) + " parameters for " +
                std::to_string(K) + " modes");
  if (mapping == WeightMapping::ShiftToLower) {
    Eigen::VectorXf w(K);
    for (int k = 0; k < K; ++k)
      w[k] = std::clamp((params[k] - face.lower[k]) / (face.upper[k] - face.lower[k]), 0.0f, 1.0f);
    return w;
  }
  Eigen::VectorXf w = Eigen::VectorXf::Zero(2 * K);
  for (int k = 0; k < K; ++k) {
    const float p = std::clamp(params[k], face.lower[k], face.upper[k]);
    if (p > 0) w[2 * k] = p / face.upper[k];
    if (p < 0) w[2 * k + 1] = p / face.lower[k];
  }
  return w;
}

}  // namespace hf::gltf
