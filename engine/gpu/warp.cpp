#include "engine/gpu/warp.h"

#include <opencv2/imgproc.hpp>

#include "engine/gl/context.h"
#include "model/core/error.h"

namespace hf::engine {

TextureWarper::TextureWarper(int size)
    : size_(size),
      target_(Texture::make_2d(size, size, GL_RGBA32F)),
      fb_(target_),
      prog_(Program::from_files({"warp.vert.glsl", "warp.frag.glsl"})) {}

cv::Mat TextureWarper::warp(const cv::Mat& texture, const geom::CoarseTopology& topology,
                            const MatX2f& px) {
  const auto& T = topology.triangles;
  const Eigen::Index L = topology.mean_img.rows();
  if (px.rows() != L)
    throw Error("GPU warp: " + std::to_string(px.rows()) + " landmark pixels for a topology of " +
                std::to_string(L) + " landmarks");
  if (texture.empty() || (texture.type() != CV_8UC3 && texture.type() != CV_32FC3))
    throw Error("GPU warp: the texture must be a non-empty 8-bit or float BGR image");
  // Per corner: mean-shape image position, then source pixel.
  std::vector<float> v;
  v.reserve(static_cast<size_t>(T.rows()) * 12);
  for (Eigen::Index t = 0; t < T.rows(); ++t)
    for (int c = 0; c < 3; ++c) {
      const int i = T(t, c);
      if (i < 0 || i >= L) throw Error("GPU warp: a triangle indexes a missing landmark");
      v.insert(v.end(), {topology.mean_img(i, 0), topology.mean_img(i, 1), px(i, 0), px(i, 1)});
    }
  vb_.allocate(GL_ARRAY_BUFFER, v.size() * sizeof(float), v.data(), GL_STREAM_DRAW);
  vao_.attribute(0, vb_, 2, 4 * sizeof(float), 0);
  vao_.attribute(1, vb_, 2, 4 * sizeof(float), 2 * sizeof(float));

  Texture src =
      Texture::make_2d(texture.cols, texture.rows, texture.type() == CV_8UC3 ? GL_RGB8 : GL_RGB32F);
  src.upload(texture);
  src.set_filter(GL_LINEAR, GL_LINEAR);

  GLint prev_fb = 0, vp[4];
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fb);
  glGetIntegerv(GL_VIEWPORT, vp);
  fb_.bind();
  glViewport(0, 0, size_, size_);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  prog_.use();
  src.bind(0);
  prog_.set("u_texture", 0);
  prog_.set("u_target_size", glm::vec2(static_cast<float>(size_)));
  prog_.set("u_source_size",
            glm::vec2(static_cast<float>(texture.cols), static_cast<float>(texture.rows)));
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(T.rows() * 3));
  glBindVertexArray(0);
  cv::Mat rgba = read_pixels(fb_.id(), 0, 0, 0, size_, size_, CV_32FC4);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev_fb));
  glViewport(vp[0], vp[1], vp[2], vp[3]);
  cv::Mat out;
  cv::cvtColor(rgba, out, cv::COLOR_BGRA2BGR);  // drop alpha; channels stay in memory order
  return out;
}

}  // namespace hf::engine
