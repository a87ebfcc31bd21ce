#pragma once
// UVs across the cylindrical map's seam (u = 0 = 1, behind the head).
#include <Eigen/Core>
#include <algorithm>
#include <array>

#include "model/core/mesh.h"

namespace hf::ingest {

// The UVs of face f's three corners (m.UV through m.FUV), unwrapped across the
// seam so the triangle stays small: when its corners span more than half the
// map in u, the low ones move up by 1 (u may then exceed 1; sample textures
// with wrap-around in x).
inline std::array<Eigen::Vector2f, 3> unwrapped_corner_uv(const Mesh& m, int f) {
  std::array<Eigen::Vector2f, 3> t;
  float lo = 1e9f, hi = -1e9f;
  for (int k = 0; k < 3; ++k) {
    t[k] = m.UV.row(m.FUV(f, k)).transpose();
    lo = std::min(lo, t[k].x());
    hi = std::max(hi, t[k].x());
  }
  if (hi - lo > 0.5f)
    for (auto& c : t)
      if (c.x() < hi - 0.5f) c.x() += 1.f;
  return t;
}

}  // namespace hf::ingest
