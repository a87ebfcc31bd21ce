#include "engine/render/model_interop.h"

#include <cmath>

#include "engine/interop.h"
#include "model/geom/coarse.h"
#include "model/pca/masked_fill.h"

namespace hf::engine {

namespace {

// Everything but the mean and mode images.
FaceData face_data_topology(const pca::AppearanceModel& m) {
  FaceData d;
  const int R = m.image_size(), L = m.num_landmarks(), K = m.num_modes();
  d.image_size = R;
  d.ray_smoothing = m.topology.ray_smoothing;
  d.pn_base = m.topology.ray_base == geom::RayBase::PnTriangles;
  const auto& T = m.topology.triangles;
  d.triangles = rows_ivec3(T);
  d.owner = geom::build_texel_map(m.topology).triangle;
  d.mean_img = rows_vec2(m.topology.mean_img);
  d.mean_shape = rows_vec3(m.mean_shape);
  for (int k = 0; k < K; ++k) {
    std::vector<glm::vec3> s(static_cast<size_t>(L));
    for (int i = 0; i < L; ++i)
      s[i] = {m.shape_modes(3 * i, k), m.shape_modes(3 * i + 1, k), m.shape_modes(3 * i + 2, k)};
    d.shape_modes.push_back(std::move(s));
    d.sd.push_back(static_cast<float>(std::sqrt(std::max(0.0, m.eigenvalues[k]))));
  }
  return d;
}

// Where the images may be non-zero: unmasked texels and the filled ones.
cv::Mat support_of(const pca::AppearanceModel& m, const pca::MaskedFill& fill) {
  const int R = m.image_size();
  cv::Mat s = m.mask == 0;
  for (int t : fill.texels) s.at<uchar>(t / R, t % R) = 255;
  return s;
}

}  // namespace

FaceData face_data_from_model(const pca::AppearanceModel& m, const geom::SubstituteOptions& sub) {
  FaceData d = face_data_topology(m);
  const int R = m.image_size(), K = m.num_modes();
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
  d.support = support_of(m, fill);
  if (fill.texels.empty()) return d;
  pca::apply_masked_fill(fill, 0, d.mean_height, d.mean_texture);
  for (int k = 0; k < K; ++k)
    pca::apply_masked_fill(fill, k + 1, d.height_modes[k], d.texture_modes[k]);
  pca::substitute_maps(fill, R, d.substitute, d.substitute_height);
  return d;
}

FaceData face_data_without_modes(const pca::AppearanceModel& m, const pca::MaskedFill& fill) {
  FaceData d = face_data_topology(m);
  d.mean_height = pca::mean_height_image(m);
  d.mean_texture = pca::mean_texture_image(m);
  if (m.mask.empty() || cv::countNonZero(m.mask) == 0) return d;
  d.mask = m.mask.clone();
  d.support = support_of(m, fill);
  if (fill.texels.empty()) return d;
  pca::apply_masked_fill(fill, 0, d.mean_height, d.mean_texture);
  pca::substitute_maps(fill, m.image_size(), d.substitute, d.substitute_height);
  return d;
}

cv::Mat face_mode_layer(const pca::AppearanceModel& m, const pca::MaskedFill& fill, int k,
                        const float* texture, const float* height) {
  const int R = m.image_size();
  cv::Mat layer(R, R, CV_32FC4, cv::Scalar::all(0));
  float* out = layer.ptr<float>(0);  // continuous: freshly allocated
  for (std::size_t i = 0; i < m.texels.size(); ++i) {
    float* p = out + 4 * static_cast<std::size_t>(m.texels[i]);
    p[0] = texture[3 * i];
    p[1] = texture[3 * i + 1];
    p[2] = texture[3 * i + 2];
    p[3] = height[i];
  }
  if (!m.mask.empty())
    for (int i = 0; i < fill.num_texels(); ++i) {
      float* p = out + 4 * static_cast<std::size_t>(fill.texels[i]);
      for (int c = 0; c < 3; ++c) p[c] = fill.texture(3 * i + c, k + 1);
      p[3] = fill.height(i, k + 1);
    }
  return layer;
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

ScanMeshData scan_mesh_from_frame(const Mesh& mesh, const cv::Mat& texture) {
  ScanMeshData d;
  d.texture = texture;
  const int nf = mesh.num_faces();
  const MatX3f vn = vertex_normals(mesh);  // zero rows: no normal, shaded as +z
  const std::vector<glm::vec3> V = rows_vec3(mesh.V), N = rows_vec3(vn);
  const bool uv = mesh.has_uv();
  d.positions.reserve(3 * static_cast<size_t>(nf));
  d.normals.reserve(d.positions.capacity());
  d.uv.reserve(d.positions.capacity());
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int i = mesh.F(f, c);
      d.positions.push_back(V[i]);
      d.normals.push_back(vn.row(i).isZero(0) ? glm::vec3(0, 0, 1) : N[i]);
      if (uv) {
        const int t = mesh.FUV(f, c);
        d.uv.push_back({mesh.UV(t, 0), 1.0f - mesh.UV(t, 1)});
      } else {
        d.uv.push_back({0.0f, 0.0f});
      }
    }
  return d;
}

}  // namespace hf::engine
