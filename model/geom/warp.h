#pragma once
// Shape-free textures (paper section 3.1): piecewise-affine warps between a
// frame's texture and the mean-shape image, through the coarse triangles. CPU
// reference; the engine's GPU path must match it.
#include <opencv2/core.hpp>

#include "model/geom/encoded_frame.h"

namespace hf::geom {

// Per texel of the mean-shape image, the source pixel in the frame's texture:
// sum_k b_k px[tri_k] (pixel convention of encoded_frame.h, not OpenCV's).
// Returns R x R CV_32FC2 (x, y); (-1e6, -1e6) outside the face.
//   px  #L x 2 the frame's landmark pixels
cv::Mat source_pixel_map(const TexelMap& texel_map, const CoarseTopology& topology,
                         const MatX2f& px);

// Warps a frame texture (CV_8UC3/CV_8UC1/CV_32FC*, any size) to the mean shape:
// bilinear cv::remap through source_pixel_map. Returns R x R, CV_32F with the
// source's channel count, values scaled to [0, 1] for 8-bit sources; 0 outside
// the face.
cv::Mat warp_to_mean(const cv::Mat& texture, const TexelMap& texel_map,
                     const CoarseTopology& topology, const MatX2f& px);

// The inverse: an image in mean-shape space (R x R, any type cv::remap takes)
// drawn back onto a frame's texture of size `out_size`, through the frame's
// landmark triangles (pixels outside them are 0). Bilinear.
cv::Mat warp_from_mean(const cv::Mat& mean_image, const CoarseTopology& topology, const MatX2f& px,
                       cv::Size out_size);

}  // namespace hf::geom
