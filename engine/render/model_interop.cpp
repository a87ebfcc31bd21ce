#include "engine/render/model_interop.h"

#include <cmath>

#include "model/geom/coarse.h"
#include "model/geom/height_process.h"
#include "model/geom/surface.h"

namespace hf::engine {

namespace {

// geom::substitute_masked's fill: each region in turn, each channel alone.
void fill_regions(cv::Mat& image, const std::vector<geom::MaskRegion>& regions) {
  std::vector<cv::Mat> ch;
  cv::split(image, ch);
  for (const auto& r : regions)
    for (auto& c : ch) geom::harmonic_fill(c, r.pixels);
  cv::merge(ch, image);
}

}  // namespace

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
  const geom::TexelMap tm = geom::build_texel_map(m.topology);
  const std::vector<geom::MaskRegion> regions = geom::mask_regions(m.mask, tm);
  if (regions.empty()) return d;
  fill_regions(d.mean_height, regions);
  fill_regions(d.mean_texture, regions);
  for (int k = 0; k < K; ++k) {
    fill_regions(d.height_modes[k], regions);
    fill_regions(d.texture_modes[k], regions);
  }
  // substitute(x) = A x + b per texel: b from x = 0, A from x = 1.
  // Per axis: the image is filled per axis (Placement::Fill), eyes stay round in mm.
  const Eigen::Vector2f mmpt = geom::mm_per_texel_xy(m.topology, m.mean_shape);
  cv::Mat h0 = cv::Mat::zeros(R, R, CV_32FC1), t0 = cv::Mat::zeros(R, R, CV_32FC3);
  cv::Mat h1 = cv::Mat::zeros(R, R, CV_32FC1), t1(R, R, CV_32FC3, cv::Scalar::all(1.0));
  geom::substitute_masked(h0, t0, regions, mmpt, sub);
  geom::substitute_masked(h1, t1, regions, mmpt, sub);
  d.substitute = cv::Mat(R, R, CV_32FC4, cv::Scalar(0, 0, 0, 1));
  d.substitute_height = h0;
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      const cv::Vec3f c = t0.at<cv::Vec3f>(y, x), one = t1.at<cv::Vec3f>(y, x);
      const float a = ((one[0] - c[0]) + (one[1] - c[1]) + (one[2] - c[2])) / 3.0f;
      d.substitute.at<cv::Vec4f>(y, x) = {c[0], c[1], c[2], a};
    }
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

ScanMeshData scan_mesh_from_frame(const Mesh& mesh, const cv::Mat& texture) {
  ScanMeshData d;
  d.texture = texture;
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  std::vector<glm::vec3> vn(static_cast<size_t>(nv), glm::vec3(0.0f));
  auto vertex = [&](int i) { return glm::vec3(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)); };
  for (int f = 0; f < nf; ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    const glm::vec3 n = glm::cross(vertex(b) - vertex(a), vertex(c) - vertex(a));  // 2 x area
    vn[a] += n;
    vn[b] += n;
    vn[c] += n;
  }
  const bool uv = mesh.has_uv();
  d.positions.reserve(3 * static_cast<size_t>(nf));
  d.normals.reserve(d.positions.capacity());
  d.uv.reserve(d.positions.capacity());
  for (int f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int i = mesh.F(f, c);
      d.positions.push_back(vertex(i));
      const float len = glm::length(vn[i]);
      d.normals.push_back(len > 0 ? vn[i] / len : glm::vec3(0, 0, 1));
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
