#pragma once
// Height images (paper section 3.2): per texel of the mean-shape image, the
// signed elevation of the frame's scan above its coarse mesh, measured along
// the interpolated normal. CPU reference (Embree 3); the engine's GPU path must
// match it.
#include <memory>
#include <opencv2/core.hpp>

#include "model/core/mesh.h"
#include "model/core/progress.h"
#include "model/geom/encoded_frame.h"

namespace hf::geom {

// Ray caster and closest-point oracle over one scan mesh (an Embree scene,
// built once per frame).
// A class for its invariant: the scene stays valid for the mesh it was built
// from; it copies the vertex and index data, so the mesh may go away.
class ScanRayCaster {
 public:
  // Throws hf::Error when a face indexes a vertex that does not exist.
  explicit ScanRayCaster(const Mesh& scan);
  ~ScanRayCaster();
  ScanRayCaster(const ScanRayCaster&) = delete;
  ScanRayCaster& operator=(const ScanRayCaster&) = delete;
  ScanRayCaster(ScanRayCaster&&) noexcept;
  ScanRayCaster& operator=(ScanRayCaster&&) noexcept;

  // Distance to the first hit along the unit direction `dir` from `origin`
  // within [0, max_t]; negative when there is none. Thread-safe.
  float cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float max_t) const;

  // Signed distance along the unit `normal` from `base` to the nearest hit
  // within +-bound (both directions cast); NaN when neither hits.
  float signed_hit(const Eigen::Vector3f& base, const Eigen::Vector3f& normal, float bound) const;

  // Point-to-surface distance (mm): the distance from p to the closest point
  // of the mesh, searched within max_dist; +inf when nothing is that close.
  // `closest` (optional) receives the closest point. Thread-safe.
  float distance(const Eigen::Vector3f& p, float max_dist,
                 Eigen::Vector3f* closest = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct HeightOptions {
  // Farthest hit accepted on either side of the coarse surface. The nose of a
  // face stands up to about 18 mm off coarse triangles spanning it; at 15 mm
  // its bridge went missing and was filled flat (docs/geometry.md).
  float bound_mm = 25.f;
};

// The raw height image of one frame: for every texel inside the coarse mesh
// (texel_map.triangle >= 0), base point and normal interpolated on the frame's
// coarse mesh (shape3d #L x 3 mm, area-weighted vertex normals), rays cast both
// ways along the normal, the nearer hit's signed distance stored (positive =
// along the normal, outward). Parallel over rows (TBB).
//   height   R x R CV_32FC1 mm; 0 where missing or outside
//   missing  R x R CV_8UC1 255 inside the face where no hit was found within the bound
struct HeightImage {
  cv::Mat height;
  cv::Mat missing;
};
HeightImage bake_heights(const ScanRayCaster& scan, const CoarseTopology& topology,
                         const TexelMap& texel_map, const MatX3f& shape3d,
                         const HeightOptions& options = {},
                         const Progress& progress = no_progress());

// Builds the caster and bakes.
HeightImage bake_heights(const Mesh& scan, const CoarseTopology& topology,
                         const TexelMap& texel_map, const MatX3f& shape3d,
                         const HeightOptions& options = {},
                         const Progress& progress = no_progress());

// The surface points of a height image: per texel inside the face,
// base + h * normal (mm), as R x R CV_32FC3 (x, y, z); NaN outside the face
// and where `missing` (may be empty) is set.
cv::Mat rebuild_points(const CoarseTopology& topology, const TexelMap& texel_map,
                       const MatX3f& shape3d, const cv::Mat& height, const cv::Mat& missing = {});

}  // namespace hf::geom
