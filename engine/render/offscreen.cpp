#include "engine/render/offscreen.h"

#include <opencv2/core.hpp>

#include "engine/gl/context.h"
#include "model/core/error.h"

namespace hf::engine {

OffscreenTarget::OffscreenTarget(int width, int height, int samples)
    : width_(width),
      height_(height),
      samples_(samples > 1 ? samples : 0),
      color_(Texture::make_2d(width, height, GL_RGBA8)) {
  if (width < 1 || height < 1) throw Error("offscreen target: the size must be positive");
  color_.set_filter(GL_NEAREST, GL_NEAREST);
  if (samples_ == 0) {
    depth_ = std::make_unique<Renderbuffer>(width, height, GL_DEPTH_COMPONENT24);
    draw_fb_.attach_color(0, color_);
    draw_fb_.attach_depth(*depth_);
    draw_fb_.check_complete();
  } else {
    resolve_fb_.attach_color(0, color_);
    resolve_fb_.check_complete();
    ms_color_ = std::make_unique<Renderbuffer>(width, height, GL_RGBA8, samples_);
    ms_depth_ = std::make_unique<Renderbuffer>(width, height, GL_DEPTH_COMPONENT24, samples_);
    draw_fb_.bind();
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                              ms_color_->id());
    draw_fb_.attach_depth(*ms_depth_);
    draw_fb_.check_complete();
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  check_gl("OffscreenTarget");
}

cv::Mat OffscreenTarget::read_rgba() {
  if (samples_ > 0) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, draw_fb_.id());
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fb_.id());
    glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  cv::Mat rgba = read_pixels(samples_ > 0 ? resolve_fb_.id() : draw_fb_.id(), 0, 0, 0, width_,
                             height_, CV_8UC4);
  cv::Mat flipped;
  cv::flip(rgba, flipped, 0);
  check_gl("OffscreenTarget::read_rgba");
  return flipped;
}

}  // namespace hf::engine
