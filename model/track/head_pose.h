#pragma once
// The rigid head motion of a capture, from its 3D scans (issue 14): each
// frame's pose relative to frame 0 by trimmed point-to-plane ICP against
// frame 0's surface. Trimming keeps the best-fitting half of the matches, so
// what moves against the skull (the jaw, the lips, the cheeks) is left out
// and the fit follows the forehead, the nose and the upper cheeks.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "model/core/mesh.h"

namespace hf::track {

// Maps a point of frame f's scan into frame 0's coordinates: p0 = R p + t (mm).
struct HeadPose {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
  float rms_mm = 0.0f;   // point-to-plane residual of the kept matches
  float matched = 1.0f;  // fraction of the sampled points that found a match
  int iterations = 0;

  Eigen::Vector3f apply(const Eigen::Vector3f& p) const { return R * p + t; }
};

struct PoseOptions {
  int max_points = 4000;      // points of the moving scan used (an even stride)
  int iterations = 40;        // at most
  float max_match_mm = 8.0f;  // matches farther than this are dropped
  float keep = 0.5f;          // fraction of the matches kept, the closest to the surface
};

// Frame 0's surface for matching: its vertices and normals in a uniform grid
// of cells, each cell's vertices stored together (their positions copied in
// cell order) and found through an open-addressing table of the occupied
// cells: the ICP's nearest-vertex queries are most of reading a capture.
class ReferenceSurface {
 public:
  explicit ReferenceSurface(const Mesh& frame0, float cell_mm = 4.0f);
  // Index of the vertex nearest p within 1.5 cells, searched for in the 27
  // cells around p's (-1 when none; ties go to the lower index).
  int nearest(const Eigen::Vector3f& p) const;
  const MatX3f& vertices() const { return V_; }
  const MatX3f& normals() const { return N_; }

 private:
  static std::int64_t key(int x, int y, int z);
  // The slot of cell `k` in the table (where it is, or the empty slot where it would be).
  std::size_t slot(std::int64_t k) const;
  MatX3f V_, N_;
  float cell_;
  std::vector<std::int64_t> keys_;          // the table: a cell's key, or kEmpty
  std::vector<std::uint32_t> begin_, end_;  // per slot: its cell's range in order_
  std::vector<int> order_;                  // vertex indices, cell by cell
  std::vector<float> xyz_;                  // their positions, 3 floats each, in that order
};

// The pose of `moving` (frame f's vertices, mm) relative to the reference,
// from `init` (the previous frame's pose: consecutive frames move little).
// Deterministic.
HeadPose register_rigid(const ReferenceSurface& reference, const MatX3f& moving,
                        const HeadPose& init, const PoseOptions& options = {});

}  // namespace hf::track
