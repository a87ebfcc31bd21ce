#pragma once
// Lifting landmarks from texture pixels to 3D (paper section 3.1): the scan
// triangle containing each landmark in texture space, and its barycentric
// coordinates carried to the triangle's 3D corners.
#include <vector>

#include "model/core/mesh.h"
#include "model/geom/encoded_frame.h"

namespace hf::geom {

// A uniform grid over texture-pixel space of a scan's triangles (per-corner
// UVs converted to pixels), for point location. Triangles spanning more than
// half the texture width (the cylindrical seam at the back of the head) are
// left out. Build once per frame: O(#F); a query tests the few triangles of
// one cell.
class UvTriangleIndex {
 public:
  // Throws hf::Error when the mesh has no UVs.
  UvTriangleIndex(const Mesh& scan, int texture_width, int texture_height);

  struct Hit {
    int face = -1;  // -1 when no triangle contains the point
    Eigen::Vector3f bary{0, 0, 0};
  };
  // The triangle containing the pixel position px (pixel convention of
  // encoded_frame.h), with a tolerance of 1e-4 in barycentric units.
  Hit locate(const Eigen::Vector2f& px) const;

  // Up to `max_points` distinct scan vertices around px (by the pixel position
  // of their UV corners), nearest first, searched up to `max_radius_px`.
  // Returns (vertex id, pixel position) pairs.
  std::vector<std::pair<int, Eigen::Vector2f>> neighbours(const Eigen::Vector2f& px, int max_points,
                                                          float max_radius_px) const;

  const Eigen::Vector2f& corner_px(int face, int k) const { return corner_px_[3 * face + k]; }
  int width() const { return width_; }  // the texture's, px

 private:
  const Mesh* mesh_;
  int width_ = 0;
  std::vector<Eigen::Vector2f> corner_px_;  // 3 per face
  Eigen::Vector2f origin_;
  float cell_ = 1.f;
  int nx_ = 1, ny_ = 1;
  std::vector<int> start_;  // CSR: faces of cell c are items_[start_[c] .. start_[c+1])
  std::vector<int> items_;
};

struct LiftOptions {
  // Landmarks in holes: a weighted least-squares fit of pixel -> 3D over the
  // nearest scan vertices (quadratic when they surround the point, affine when
  // they lie to one side of it), all on one connected piece of the scan: the
  // largest of those holding the nearest 2 * fit_points (through a hole in
  // the skin the texture can show the inside of the mouth, a piece of its own).
  int fit_points = 24;
  float max_search_px = 200.f;
  // A landmark off the scan's edge (no scan beyond it in some directions) is lifted
  // as if it stood no farther beyond the nearest scan vertex than this (px of
  // a 512 px wide texture, in proportion above), along the way to it: an
  // affine fit extrapolated 40-60 px past the edge put a landmark under a
  // dropped jaw 216 mm from the scan (the texture still shows the neck there,
  // the scan does not), and the model's surface 55 mm off around it.
  float max_outside_px = 4.f;
};

struct LiftResult {
  MatX3f xyz;                      // #L x 3 mm
  std::vector<LiftStatus> status;  // OnSurface or InHole
  VecXi face;                      // #L the containing scan face, -1 in a hole
};

// Lifts each landmark pixel (#L x 2, texture pixels of this frame) onto the
// frame's scan. Throws hf::Error when a landmark has no scan vertex within
// max_search_px.
LiftResult lift_landmarks(const UvTriangleIndex& index, const Mesh& scan, const MatX2f& px,
                          const LiftOptions& options = {});
LiftResult lift_landmarks(const Mesh& scan, int texture_width, int texture_height, const MatX2f& px,
                          const LiftOptions& options = {});

// The cosine below which a lifted coarse triangle counts as turned over on the
// face (turned_on_face): its normal more than 78 degrees from its rays.
inline constexpr float kTurnedCos = 0.2f;

// The lifted counterpart of unfold_coarse_frame (coarse.h): a coarse triangle
// whose lifted 3D normal turns from its corners' ray directions
// (ray_normals; cosine below min_cos) is turned over on the face although its
// pixels may not be (border landmarks squashed along the capture's edge or
// lifted onto the neck the texture holds below a dropped jaw, fills under
// the jaw). Its movable corners are moved to their ring's prediction
// (predict_from_ring), to where the nearest matched landmarks put them
// (complete_landmarks: a cluster of fills has no matched ring), or halfway
// to their ring's centre (the mesh gives way where both predictions stay
// on the wrong part of the body), whichever leaves the fewest triangles
// turned (in that order on a tie), and lifted again, in rounds taken only
// when fewer triangles are turned. Deterministic. Returns the triangles
// still turned.
int unfold_lifted_frame(const UvTriangleIndex& index, const Mesh& scan, MatX2f& px,
                        const CoarseTopology& topology, const std::vector<char>& movable,
                        float min_cos = kTurnedCos, int rounds = 10);

// The coarse triangles of one frame's lifted shape turned over on the face:
// a triangle whose normal turns from its corners' ray directions
// (ray_normals; the cosine of its angle to their sum below min_cos). out[t]
// flags each; returns how many.
int turned_on_face(const CoarseTopology& topology, const MatX3f& xyz, float min_cos,
                   std::vector<char>& out);

// What unfold_lifted_frame leaves turned over, moved in 3D. Under a jaw
// dropped wide, the underside of the chin turns away from the cylinder's
// axis: the texture holds only the outer layer, and a filled landmark there,
// lifted through it, lands on the front of the chin or on the neck wherever
// its pixel goes (seed 202, frame 64: 15-54 mm from its true place), and
// its coarse triangles turn over. Each movable corner (movable[i]) of a
// turned triangle, in vertex order, tries two proposals: the rigid motion
// since `reference` (another frame's lifted shape) of the fixed vertices
// within two rings of it, applied to its reference position, and its
// one-ring's centre; and a quarter and half of the way to each. It takes the
// one that leaves the fewest triangles turned, the least move among those
// (the nearest the scan), when that is fewer than now; in rounds, until
// none is turned, none moves, or `rounds` have passed. An empty `reference`
// leaves out the rigid proposal. A moved vertex is off the scan; heights are
// measured from where it is. Deterministic. Returns the triangles still
// turned.
int unturn_in_3d(MatX3f& xyz, const CoarseTopology& topology, const std::vector<char>& movable,
                 const MatX3f& reference, float min_cos = kTurnedCos, int rounds = 10);

// Pixel positions for landmarks lost by the tracker: each invalid landmark is
// placed by the affine map, fitted from the mean shape to this frame, of its
// nearest valid neighbours in the mean shape (at least 3; all valid ones when
// fewer). px #L x 2, valid #L (empty: nothing to do). Returns the completed
// #L x 2 positions.
MatX2f complete_landmarks(const MatX2f& px, const ValidMask& valid, const MatX2f& mean_px,
                          int neighbours = 6);

}  // namespace hf::geom
