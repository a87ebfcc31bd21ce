#pragma once
// Ground truth of the synthetic sequence: material points spread over the
// face, and whether a point is seen in a frame's texture.
#include <cstdint>
#include <vector>

#include "model/synth/head.h"
#include "model/synth/raster.h"

namespace hf::synth {

// About `count` points of the rest skin spread evenly over the face (farthest-
// point sampling of random surface points), away from the eyes, the lip line,
// the nostrils and the crop's rim. Deterministic for a seed.
std::vector<SurfacePoint> select_material_points(const Head& head, int count, std::uint64_t seed);

// Whether material point s of the deformed head (positions V, normals N) is
// what the frame's texture shows at its projection: the outermost skin there,
// facing outward. `r` is the frame's raster.
bool point_visible(const Head& head, const MatX3f& V, const MatX3f& N, const CylRaster& r,
                   const SurfacePoint& s);

// The first part of point_visible only: s projects into the texture and its
// normal faces outward (no test of what covers it). For the midpoint features
// (mouth corners), whose two lip points sit at the lip seam, where the seam's
// own inner-mouth band covers them from pixel to pixel.
bool point_facing(const Head& head, const MatX3f& V, const MatX3f& N, const CylRaster& r,
                  const SurfacePoint& s);

// Position of s on the deformed surface.
Eigen::Vector3f surface_point(const MatX3i& F, const MatX3f& V, const SurfacePoint& s);

}  // namespace hf::synth
