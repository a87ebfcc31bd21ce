#include "engine/render/model_interop.h"

#include <cmath>

#include "model/pca/masked_fill.h"

namespace hf::engine {

FaceData face_data_from_model(const pca::AppearanceModel& m, const geom::SubstituteOptions& sub) {
  FaceData d;
  const int R = m.image_size(), L = m.num_landmarks(), K = m.num_modes();
  d.image_size = R;
  const auto& T = m.topology.triangles;
  for (Eigen::Index t = 0; t < T.rows(); ++t) d.triangles.push_back({T(t, 0), T(t, 1), T(t, 2)});
  for (int i = 0; i < L; ++i) {
    d.mean_img.push_back({m.topology.mean_img(i, 0), m.topology.mean_img(i, 1)});
    d.mean_shape.push_back({m.mean_shape(i, 0), m.mean_shape(i, 1), m.mean_shape(i, 2)});
  }
  for (int k = 0; k < K; ++k) {
    std::vector<glm::vec3> s(static_cast<size_t>(L));
    for (int i = 0; i < L; ++i)
      s[i] = {m.shape_modes(3 * i, k), m.shape_modes(3 * i + 1, k), m.shape_modes(3 * i + 2, k)};
    d.shape_modes.push_back(std::move(s));
    d.sd.push_back(static_cast<float>(std::sqrt(std::max(0.0, m.eigenvalues[k]))));
  }
  d.mean_height = pca::mean_height_image(m);
  d.mean_texture = pca::mean_texture_image(m);
  for (int k = 0; k < K; ++k) {
    d.height_modes.push_back(pca::mode_height_image(m, k));
    d.texture_modes.push_back(pca::mode_texture_image(m, k));
  }
  if (m.mask.empty() || cv::countNonZero(m.mask) == 0) return d;

  d.mask = m.mask.clone();
  // The fills and the substitute map: the model folder's prepared ones
  // (pca::MaskedFill) when they match the mask and options, else computed.
  const pca::MaskedFill fill = pca::masked_fill_for(m, sub);
  if (fill.texels.empty()) return d;
  pca::apply_masked_fill(fill, 0, d.mean_height, d.mean_texture);
  for (int k = 0; k < K; ++k) pca::apply_masked_fill(fill, k + 1, d.height_modes[k], d.texture_modes[k]);
  pca::substitute_maps(fill, R, d.substitute, d.substitute_height);
  return d;
}

GridData grid_from_lod(const geom::LodGrid& g) {
  GridData out;
  out.level = g.level;
  const int n = g.num_points();
  out.triangle.resize(static_cast<size_t>(n));
  out.bary.resize(static_cast<size_t>(n));
  out.uv.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    out.triangle[i] = g.triangle[i];
    out.bary[i] = {g.bary(i, 0), g.bary(i, 1), g.bary(i, 2)};
    out.uv[i] = {g.uv(i, 0), g.uv(i, 1)};
  }
  out.faces.resize(static_cast<size_t>(g.num_faces()));
  for (int f = 0; f < g.num_faces(); ++f)
    out.faces[f] = {g.faces(f, 0), g.faces(f, 1), g.faces(f, 2)};
  return out;
}

}  // namespace hf::engine
