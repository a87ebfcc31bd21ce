#include "engine/render/image_view.h"

namespace hf::engine {

ImageView::ImageView(int size)
    : size_(size),
      out_(Texture::make_2d(size, size, GL_RGBA8)),
      fb_(out_),
      prog_(Program::from_files({"fullscreen.vert.glsl", "image_view.frag.glsl"})) {}

void ImageView::render(const Texture& synth, const Texture* mask, ImageKind kind, float range) {
  GLint prev_fb = 0, vp[4];
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fb);
  glGetIntegerv(GL_VIEWPORT, vp);
  fb_.bind();
  glViewport(0, 0, size_, size_);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  prog_.use();
  synth.bind(0);
  prog_.set("u_synth", 0);
  if (mask) mask->bind(1);
  prog_.set("u_mask", 1);
  prog_.set("u_has_mask", mask ? 1 : 0);
  prog_.set("u_kind", static_cast<int>(kind));
  prog_.set("u_range", range);
  vao_.bind();
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev_fb));
  glViewport(vp[0], vp[1], vp[2], vp[3]);
}

}  // namespace hf::engine
