#pragma once
// The shared representations of the geometry stage (DESIGN.md): the coarse
// topology on the mean 2D shape, the mean-shape image space, and one frame
// encoded in it. Produced by model/geom, consumed by model/pca, the engine and
// the exporter.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "model/scan/mesh.h"

namespace hf::geom {

// Fixed topology of the coarse mesh, shared by every frame.
//   triangles  #T x 3 indices into the landmarks (counter-clockwise in image space)
//   mean_px    #L x 2 mean 2D shape, texture pixels of the source textures
//   image_size R: the mean-shape image space is R x R texels
//   mean_img   #L x 2 the mean shape placed in the R x R image (texel units)
struct CoarseTopology {
  MatX3i triangles;
  MatX2f mean_px;
  int image_size = 512;
  MatX2f mean_img;
};

// Per texel of the R x R mean-shape image: which coarse triangle covers it and
// its barycentric coordinates there (triangle -1: outside the face).
struct TexelMap {
  int size = 0;
  cv::Mat triangle;     // CV_32SC1, R x R
  cv::Mat barycentric;  // CV_32FC3, R x R (b0, b1, b2)
};

// One scan frame in the mean-shape image space.
//   shape3d  #L x 3 the coarse landmarks lifted to 3D, mm (the frame's own pose)
//   texture  R x R CV_32FC3 BGR in [0, 1], shape-free (warped to the mean shape)
//   height   R x R CV_32FC1 signed elevation along the coarse normal, mm
//   missing  R x R CV_8UC1, 255 where no height was found before inpainting
struct EncodedFrame {
  int frame = 0;
  MatX3f shape3d;
  cv::Mat texture;
  cv::Mat height;
  cv::Mat missing;
};

}  // namespace hf::geom
