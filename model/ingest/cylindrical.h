#pragma once
// A scan mesh laid out in the cylindrical texture space of docs/scan-format.md: its
// per-corner cylindrical UVs (seam-aware) and its rasterisation there (which
// triangle, and where in it, each cylindrical texel shows).
#include <opencv2/core.hpp>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"

namespace hf::ingest {

// `mesh` with its UV / FUV replaced by the cylindrical projection of every
// corner (docs/scan-format.md "cylindrical", OBJ convention: v up). V and F are kept.
// UV holds one row per vertex (row i = vertex i), followed by extra rows for
// the corners of triangles that straddle the u wrap-around seam (behind the
// head, where atan2 jumps from +pi to -pi): such a triangle's corners are
// unwrapped to one side, so some of its u lie in (1, 1.5); u and u - 1 name
// the same texel column of the (wrapping) cylindrical texture.
Mesh with_cylindrical_uv(const Mesh& mesh, const Cylinder& cylinder);

// The rasterisation of a mesh in a width x height cylindrical texture.
//   face    CV_32SC1, the triangle seen at each texel centre, -1 where none
//   bary    CV_32FC3, its barycentric coordinates there (in cylindrical space)
//   radius  CV_32FC1, the distance of that surface point from the axis, mm
// Where several layers of the surface cover a texel, the outermost (largest
// radius) wins, as a cylindrical scanner looking inward would see it.
struct CylindricalRaster {
  cv::Mat face;
  cv::Mat bary;
  cv::Mat radius;

  cv::Mat covered() const { return face >= 0; }  // CV_8UC1, 255 where a triangle is seen
};

// Rasterises `mesh` (any UVs; its cylindrical layout is computed here from V)
// into a `size` cylindrical texture. Triangles across the seam are drawn on
// both sides of the image. Cost: one pass over the triangles' texels.
CylindricalRaster rasterise_cylindrical(const Mesh& mesh, const Cylinder& cylinder, cv::Size size);

// The 3D point (mm) of texel (x, y) of a raster: the barycentric combination
// of its triangle's corners. Precondition: raster.face(y, x) >= 0.
Eigen::Vector3f surface_point(const Mesh& mesh, const CylindricalRaster& raster, int x, int y);

}  // namespace hf::ingest
