#include "engine/gpu/bake.h"

#include <Eigen/Dense>
#include <algorithm>
#include <glm/glm.hpp>

#include "engine/gl/context.h"
#include "engine/interop.h"
#include "model/core/error.h"

namespace hf::engine {

HeightBaker::HeightBaker(int size)
    : size_(size),
      color_(Texture::make_2d(size, size, GL_RG32F)),
      depth_(Texture::make_2d(size, size, GL_DEPTH_COMPONENT32F)),
      prog_(Program::from_files({"bake.vert.glsl", "bake.frag.glsl"})) {
  color_.set_filter(GL_NEAREST, GL_NEAREST);
  depth_.set_filter(GL_NEAREST, GL_NEAREST);
  fb_.attach_color(0, color_);
  fb_.attach_depth(depth_);
  fb_.check_complete();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void HeightBaker::set_scan(const Mesh& scan) {
  const int nv = scan.num_vertices();
  for (int f = 0; f < scan.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      if (scan.F(f, c) < 0 || scan.F(f, c) >= nv)
        throw Error("GPU baking: scan face " + std::to_string(f) + " indexes vertex " +
                    std::to_string(scan.F(f, c)) + " of " + std::to_string(nv));
  vb_.allocate(GL_ARRAY_BUFFER, static_cast<size_t>(scan.V.size()) * sizeof(float), scan.V.data());
  ib_.allocate(GL_ELEMENT_ARRAY_BUFFER, static_cast<size_t>(scan.F.size()) * sizeof(int),
               scan.F.data());
  vao_.attribute(0, vb_, 3, 3 * sizeof(float), 0);
  vao_.elements(ib_);
  glBindVertexArray(0);
  scan_indices_ = static_cast<int>(scan.F.size());
}

GpuHeightImage HeightBaker::bake(const geom::CoarseTopology& topology,
                                 const geom::TexelMap& texel_map, const MatX3f& shape3d,
                                 const GpuHeightOptions& options) {
  if (texel_map.size != size_ || texel_map.triangle.rows != size_)
    throw Error("GPU baking: the texel map is " + std::to_string(texel_map.size) +
                " texels wide, the baker " + std::to_string(size_));
  if (shape3d.rows() != topology.mean_img.rows())
    throw Error("GPU baking: shape3d has " + std::to_string(shape3d.rows()) +
                " landmarks, the topology " + std::to_string(topology.mean_img.rows()));
  const float bound = options.bound_mm;
  Texture owner = Texture::make_2d(size_, size_, GL_R32I);
  owner.set_filter(GL_NEAREST, GL_NEAREST);
  owner.upload(texel_map.triangle);

  GLint prev_fb = 0, vp[4];
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fb);
  glGetIntegerv(GL_VIEWPORT, vp);
  fb_.bind();
  glViewport(0, 0, size_, size_);
  glClearColor(0, 0, 0, 0);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_SCISSOR_TEST);
  prog_.use();
  owner.bind(0);
  prog_.set("u_owner", 0);
  prog_.set("u_bound", bound);
  vao_.bind();
  const auto& T = topology.triangles;
  const float R = static_cast<float>(size_);
  for (int t = 0; t < T.rows(); ++t) {
    const Eigen::Vector3f P0 = shape3d.row(T(t, 0)), P1 = shape3d.row(T(t, 1)),
                          P2 = shape3d.row(T(t, 2));
    const Eigen::Vector2f q0 = topology.mean_img.row(T(t, 0)), q1 = topology.mean_img.row(T(t, 1)),
                          q2 = topology.mean_img.row(T(t, 2));
    const Eigen::Vector3f e1 = P1 - P0, e2 = P2 - P0;
    Eigen::Vector3f n = e1.cross(e2);
    if (n.norm() < 1e-12f) continue;  // degenerate in 3D: no camera
    n.normalize();
    Eigen::Matrix3f M;
    M << e1, e2, n;
    if (std::abs(M.determinant()) < 1e-12f) continue;
    // X -> (s, u, d) -> (image q, d) -> clip.
    Eigen::Matrix3f Minv = M.inverse();
    Eigen::Matrix<float, 3, 3> A;  // rows: clip x, clip y, clip z as functions of (s, u, d)
    const Eigen::Vector2f Q1 = q1 - q0, Q2 = q2 - q0;
    A << 2 * Q1.x() / R, 2 * Q2.x() / R, 0,  //
        2 * Q1.y() / R, 2 * Q2.y() / R, 0,   //
        0, 0, 1.0f / bound;
    const Eigen::Matrix3f lin = A * Minv;
    const Eigen::Vector3f off =
        Eigen::Vector3f(2 * q0.x() / R - 1, 2 * q0.y() / R - 1, 0) - lin * P0;
    glm::mat4 cam(1.0f);  // column-major: cam[c][r]
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cam[c][r] = lin(r, c);
      cam[3][r] = off(r);
    }
    // Scissor to the triangle's texels (integer bounds of its image corners).
    const float xmin = std::min({q0.x(), q1.x(), q2.x()}),
                xmax = std::max({q0.x(), q1.x(), q2.x()});
    const float ymin = std::min({q0.y(), q1.y(), q2.y()}),
                ymax = std::max({q0.y(), q1.y(), q2.y()});
    const int x0 = std::clamp(static_cast<int>(std::floor(xmin)), 0, size_);
    const int y0 = std::clamp(static_cast<int>(std::floor(ymin)), 0, size_);
    const int x1 = std::clamp(static_cast<int>(std::ceil(xmax)) + 1, 0, size_);
    const int y1 = std::clamp(static_cast<int>(std::ceil(ymax)) + 1, 0, size_);
    if (x1 <= x0 || y1 <= y0) continue;
    glScissor(x0, y0, x1 - x0, y1 - y0);
    prog_.set("u_camera", cam);
    prog_.set("u_p0", to_glm(P0));
    prog_.set("u_n", to_glm(n));
    prog_.set("u_triangle", t);
    glDrawElements(GL_TRIANGLES, scan_indices_, GL_UNSIGNED_INT, nullptr);
  }
  glDisable(GL_SCISSOR_TEST);
  glBindVertexArray(0);
  cv::Mat rg = read_pixels(fb_.id(), 0, 0, 0, size_, size_, CV_32FC2);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev_fb));
  glViewport(vp[0], vp[1], vp[2], vp[3]);
  check_gl("HeightBaker::bake");

  GpuHeightImage out;
  out.height = cv::Mat::zeros(size_, size_, CV_32FC1);
  out.missing = cv::Mat::zeros(size_, size_, CV_8UC1);
  for (int y = 0; y < size_; ++y)
    for (int x = 0; x < size_; ++x) {
      if (texel_map.triangle.at<int>(y, x) < 0) continue;
      const cv::Vec2f v = rg.at<cv::Vec2f>(y, x);
      if (v[1] > 0.5f)
        out.height.at<float>(y, x) = v[0];
      else
        out.missing.at<uchar>(y, x) = 255;
    }
  return out;
}

}  // namespace hf::engine
