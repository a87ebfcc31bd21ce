#pragma once
// Rasterising a deformed head in cylindrical texture space (docs/scan-format.md's
// projection): per pixel, the outermost triangle (largest distance from the
// axis, what a camera outside sees) and the barycentric coordinates there.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/synth/head.h"
#include "model/synth/skin.h"

namespace hf::synth {

struct CylRaster {
  int width = 0, height = 0;
  MatX2f px;                  // #V x 2 projected vertices, (col, row) in this raster's pixels
  std::vector<int> tri;       // width*height, -1 where no surface
  std::vector<float> l0, l1;  // barycentrics of corners 0 and 1 (corner 2: 1 - l0 - l1)
  std::vector<float> radius;  // distance from the axis, mm

  int at(int col, int row) const { return tri[static_cast<size_t>(row) * width + col]; }
};

// Samples at pixel centres (col + 0.5, row + 0.5). Triangles are tested
// without culling; the largest radius wins.
// `deep` (optional, #F): triangles that may turn behind the cylinder's axis
// (the inside of the mouth, once the jaw opens wide and the head turns);
// they are skipped where they would span a wide angle of the cylinder or lie
// deep inside the head, never what the scanner sees from outside.
CylRaster rasterise(const MatX3f& V, const MatX3i& F, const Cylinder& cyl, int width, int height,
                    const std::vector<bool>* deep = nullptr);

// Barycentric coordinates of image point q in triangle f of the raster
// (unclamped; may be negative outside).
Eigen::Vector3f raster_bary(const CylRaster& r, const MatX3i& F, int f, const Eigen::Vector2f& q);

// The frame's texture: each raster pixel takes the material colour at the
// rest position its barycentrics interpolate (so the texture is exact, not
// resampled), lit softly by the deformed normals, then box-filtered down to
// `size` (antialiasing; the raster is an integer multiple of it in each
// direction). Returns CV_8UC3 BGR of that size.
cv::Mat render_texture(const CylRaster& r, const Head& head, const MatX3f& normals,
                       const SkinMaterial& skin, cv::Size size);

}  // namespace hf::synth
