#pragma once
// The one place where Eigen (model/) meets glm (engine/). Everything the
// engine takes from the model crosses here, by value.
#include <Eigen/Core>
#include <glm/glm.hpp>
#include <vector>

#include "model/core/mesh.h"

namespace hf::engine {

inline glm::vec2 to_glm(const Eigen::Vector2f& v) { return {v.x(), v.y()}; }
inline glm::vec3 to_glm(const Eigen::Vector3f& v) { return {v.x(), v.y(), v.z()}; }
inline glm::vec4 to_glm(const Eigen::Vector4f& v) { return {v.x(), v.y(), v.z(), v.w()}; }
// Eigen is column-major by default, like glm: element (r, c) maps to m[c][r].
inline glm::mat4 to_glm(const Eigen::Matrix4f& m) {
  glm::mat4 g;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) g[c][r] = m(r, c);
  return g;
}
inline glm::mat3 to_glm(const Eigen::Matrix3f& m) {
  glm::mat3 g;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) g[c][r] = m(r, c);
  return g;
}
inline Eigen::Vector3f to_eigen(const glm::vec3& v) { return {v.x, v.y, v.z}; }
inline Eigen::Matrix4f to_eigen(const glm::mat4& g) {
  Eigen::Matrix4f m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m(r, c) = g[c][r];
  return m;
}

// Rows of an #N x 3 (or x 2) matrix as glm vectors.
template <typename Derived>
std::vector<glm::vec3> rows_vec3(const Eigen::MatrixBase<Derived>& m) {
  std::vector<glm::vec3> out(static_cast<size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    out[static_cast<size_t>(i)] = {float(m(i, 0)), float(m(i, 1)), float(m(i, 2))};
  return out;
}
template <typename Derived>
std::vector<glm::vec2> rows_vec2(const Eigen::MatrixBase<Derived>& m) {
  std::vector<glm::vec2> out(static_cast<size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    out[static_cast<size_t>(i)] = {float(m(i, 0)), float(m(i, 1))};
  return out;
}
template <typename Derived>
std::vector<glm::ivec3> rows_ivec3(const Eigen::MatrixBase<Derived>& m) {
  std::vector<glm::ivec3> out(static_cast<size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    out[static_cast<size_t>(i)] = {int(m(i, 0)), int(m(i, 1)), int(m(i, 2))};
  return out;
}

}  // namespace hf::engine
