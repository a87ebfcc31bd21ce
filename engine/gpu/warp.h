#pragma once
// GPU piecewise-affine warp of a frame's texture onto the mean shape
// (Sidorov et al. 2007, section 3.1: "the coarse mesh rendered into a
// framebuffer"): each coarse triangle is drawn at its mean-shape image
// position, textured from the frame's texture at the frame's landmark
// pixels. The rasteriser's affine interpolation is the per-triangle affine
// map, bilinear filtering the sampling; the CPU path (geom's TexelMap +
// remap) computes the same numbers.
#include <memory>
#include <opencv2/core.hpp>

#include "engine/gl/objects.h"
#include "engine/gl/shader.h"
#include "model/geom/encoded_frame.h"

namespace hf::engine {

class TextureWarper {
 public:
  // Output images are size x size. Needs a current GL 3.3 context.
  explicit TextureWarper(int size);

  // Warps `texture` (CV_8UC3 or CV_32FC3, BGR; any size) onto the mean shape:
  //   topology  triangles #T x 3 and mean_img #L x 2 (texels of the R x R
  //             output; R = the size given at construction)
  //   px        #L x 2 the frame's landmark pixels in `texture` (pixel
  //             convention of encoded_frame.h: centres at +0.5)
  // Returns R x R CV_32FC3 BGR in [0, 1] (8-bit input scaled by 1/255);
  // texels whose centre no triangle covers are 0.
  cv::Mat warp(const cv::Mat& texture, const geom::CoarseTopology& topology, const MatX2f& px);

 private:
  int size_;
  Texture target_;
  Framebuffer fb_;
  Program prog_;
  Buffer vb_;
  VertexArray vao_;
};

}  // namespace hf::engine
