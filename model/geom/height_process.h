#pragma once
// Height image processing as image operations (paper section 3.2): filling
// missing texels, optional denoising, optional added fine detail. All on
// float images (mm), never through an 8/16-bit copy.
#include <opencv2/core.hpp>

#include "model/geom/encoded_frame.h"

namespace hf::geom {

// Membrane (harmonic) fill: texels where `unknown` (CV_8UC1) is non-zero get
// the solution of Laplace's equation with the known texels as boundary
// values, by a multigrid push-pull (restrict the known values, solve the
// coarse level, prolong as the initial guess) plus red-black SOR relaxation at
// every level. `image` CV_32FC1 is filled in place. A linear field is
// reproduced exactly in its interior. No-op when nothing is known.
void harmonic_fill(cv::Mat& image, const cv::Mat& unknown, int iterations = 24);

enum class Denoise { None, Gaussian, Bilateral };
enum class Detail { None, FromTexture };

struct HeightProcessOptions {
  // Fill the texels outside the face as well, so bilinear sampling at the
  // face's border (LOD regeneration, the GPU renderer) does not mix in zeros.
  bool fill_outside = true;
  int fill_iterations = 24;
  Denoise denoise = Denoise::None;
  float gaussian_sigma_px = 1.0f;
  float bilateral_sigma_px = 2.0f;  // spatial
  float bilateral_sigma_mm = 0.3f;  // range
  // Fine detail from the shape-free texture's high frequencies (pores,
  // wrinkles): h += gain * (Y - blur(Y)), Y the luminance in [0, 1].
  Detail detail = Detail::None;
  float detail_gain_mm = 0.2f;
  float detail_sigma_px = 2.0f;
};

// Fills the missing texels (and the outside, per options) of a raw height
// image, then denoises and adds detail inside the face. height CV_32FC1 mm;
// missing CV_8UC1; texture the shape-free CV_32FC3 (only for Detail::FromTexture).
// Returns the processed image; the inputs are not changed.
cv::Mat process_height(const cv::Mat& height, const cv::Mat& missing, const TexelMap& texel_map,
                       const HeightProcessOptions& options = {}, const cv::Mat& texture = {});

}  // namespace hf::geom
