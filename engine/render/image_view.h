#pragma once
// Pictures of the mean-shape image space for the GUI: the synthesized
// texture, its height as a colour map, and the mask over the texture, drawn
// by a shader into an RGBA8 texture (no read-back) that ImGui can show.
#include "engine/gl/objects.h"
#include "engine/gl/shader.h"

namespace hf::engine {

enum class ImageKind { Texture, Height, Mask };

class ImageView {
 public:
  // size x size RGBA8 output.
  explicit ImageView(int size);
  // synth: RGBA32F (rgb BGR texture, a height mm); mask: R8 or null.
  void render(const Texture& synth, const Texture* mask, ImageKind kind, float height_range_mm);
  const Texture& texture() const { return out_; }

 private:
  int size_;
  Texture out_;
  Framebuffer fb_;
  Program prog_;
  VertexArray vao_;
};

}  // namespace hf::engine
