#pragma once
// An offscreen render target standing in for a window's default framebuffer
// (the GUI's headless mode, benchmarks): RGBA8 colour + 24-bit depth, with
// optional multisampling resolved into a single-sample RGBA8 texture, so a
// headless frame is rasterised like a window with the same sample count.
#include <memory>
#include <opencv2/core.hpp>

#include "engine/gl/objects.h"

namespace hf::engine {

class OffscreenTarget {
 public:
  // width x height pixels; samples 0 or 1: no multisampling. Needs a current
  // GL 3.3 context. Throws hf::Error when the framebuffer is incomplete.
  OffscreenTarget(int width, int height, int samples = 0);
  int width() const { return width_; }
  int height() const { return height_; }
  // The framebuffer to draw into (the multisampled one when samples > 1).
  GLuint draw_framebuffer() const { return draw_fb_.id(); }
  // Resolves the samples (no-op without multisampling) and reads the frame
  // as a CV_8UC4 RGBA image, top row first (flipped from GL's bottom-up).
  cv::Mat read_rgba();

 private:
  int width_, height_, samples_;
  Texture color_;
  std::unique_ptr<Renderbuffer> depth_;
  Framebuffer draw_fb_;     // colour_ + depth_, or the multisampled renderbuffers
  Framebuffer resolve_fb_;  // colour_ (multisampled only)
  std::unique_ptr<Renderbuffer> ms_color_, ms_depth_;
};

}  // namespace hf::engine
