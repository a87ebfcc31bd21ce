#pragma once
// Moving things between two UV layouts of one mesh (for example its atlas and
// its cylindrical map): points (landmarks) and images (masks). Both layouts
// are per-corner UVs (Mesh::UV / FUV, OBJ convention) over the same V and F.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "model/core/mesh.h"

namespace hf::ingest {

struct SurfaceLocation {
  int face = -1;
  Eigen::Vector3f bary = Eigen::Vector3f::Zero();
};

// The triangle (and barycentric coordinates) whose UVs contain `uv`, or the
// nearest one within about `tolerance` (UV units) of it, its barycentric
// coordinates then extrapolated (some negative: a point just off the
// surface, in a hole, keeps its place relative to the nearest triangle);
// nullopt when none. A
// triangle whose u span exceeds 1/2 is taken as wrapping around u = 1 (the
// cylindrical seam). Linear in the number of faces.
std::optional<SurfaceLocation> locate_uv(const Mesh& layout, const Eigen::Vector2f& uv,
                                         float tolerance = 1e-3f);

// The UV of a surface location in `layout` (u may exceed 1 across a seam).
Eigen::Vector2f uv_at(const Mesh& layout, const SurfaceLocation& where);

// Re-renders `image` (CV_8UC1 or CV_8UC3, laid out by `from`) into the
// layout `to` (same V and F): every texel of a `to_size` image inside a
// triangle of `to` takes `image`'s value (bilinear, u wrapping when
// `from_wraps`) at the same surface point; 0 elsewhere.
cv::Mat transfer_image(const Mesh& from, const cv::Mat& image, bool from_wraps, const Mesh& to,
                       cv::Size to_size);

// Masks (CV_8UC1, 255 = leave out) meant for the eyes and the inner mouth,
// which scans often leave as holes, while a mask in an atlas can mark only
// the surface. Both take `covered` (CV_8UC1, where the surface is, in the
// mask's layout); a hole is a connected uncovered region not reaching the
// image border.
// mark_hole_rims: a hole at least half masked gets its one-texel rim on the
// surface masked too (before the mask moves into an atlas).
void mark_hole_rims(cv::Mat& mask, const cv::Mat& covered);
// mask_holes: a hole whose rim (2 texels) is at least a quarter masked is
// masked whole (after a mask came back from an atlas). Conservative: the
// result masks the original mask's holes plus at most their rims.
void mask_holes(cv::Mat& mask, const cv::Mat& covered);

}  // namespace hf::ingest
