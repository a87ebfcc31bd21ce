#pragma once
// The coarse topology (paper section 3): a Delaunay triangulation of the
// landmarks on their mean 2D shape, and its rasterisation into the mean-shape
// image space (TexelMap).
#include <functional>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "model/geom/encoded_frame.h"

namespace hf::geom {

struct ProcrustesOptions {
  int iterations = 10;
  // Similarity (scale, rotation, translation) or translation + scale only.
  enum class Transform { Similarity, ScaleTranslation } transform = Transform::Similarity;
};

// Generalised Procrustes mean of per-frame 2D landmark shapes.
//   frames  F shapes, each #L x 2 texture pixels
//   valid   F masks of #L (true = tracked in that frame); may be empty (all valid),
//           or hold empty masks for frames where every landmark is valid
// Returns the #L x 2 mean shape expressed in the pose of the frame with the most
// valid landmarks (so it stays in texture pixels of the source textures). A
// landmark valid in no frame gets the position predicted from its reference
// frame pixel. Throws hf::Error when no frame is given or shapes differ in size.
MatX2f procrustes_mean(const std::vector<MatX2f>& frames, const std::vector<ValidMask>& valid = {},
                       const ProcrustesOptions& options = {});

// A similarity s*R*p + t fitted to map `from` onto `to` over the rows where
// `weight` > 0 (least squares, Umeyama). Returns the 2 x 3 matrix [sR | t].
Eigen::Matrix<float, 2, 3> fit_similarity(const MatX2f& from, const MatX2f& to,
                                          const Eigen::VectorXf& weight);

// The smoothing of the ray directions a new topology gets (see
// ray_normal_stencil in surface.h).
inline constexpr int kDefaultRaySmoothing = 8;
// Where a new topology's rays start (CoarseTopology::ray_base): on the PN
// triangles. With the triangulation in the image's own space neither base
// folds more than the truth, but the flat triangles' kinks along the coarse
// edges show as thin seams (docs/geometry.md, "Ray directions").
inline constexpr RayBase kDefaultRayBase = RayBase::PnTriangles;

struct TopologyOptions {
  int image_size = 512;           // R of the mean-shape image
  float margin_fraction = 0.04f;  // free border of the mean shape in the image, fraction of R
  // Boundary triangles are peeled off (repeatedly, from the outside in, so no
  // hole is ever opened inside the mesh) while one of these holds:
  float min_angle_deg = 12.f;  // a sliver: smallest angle below this
  float max_angle_deg =
      135.f;  // ... or, flat against its longest edge on the boundary: largest above this
  float max_edge_factor = 3.f;  // an edge on the boundary longer than this times the median edge
  // (Angles and lengths are those in the R x R image, see triangulate_mean_shape.)
  // Optional coverage in the mean_px frame (source texture pixels, CV_8UC1,
  // non-zero = face): a triangle whose centroid is outside it is removed
  // wherever it lies (also inside the mesh).
  cv::Mat coverage;
  // How the mean shape is laid into the R x R image: Uniform keeps its aspect
  // (one scale); Fill scales x and y separately to fill the square, which
  // spends the texels evenly on a face that is narrow in a cylindrical
  // texture (the piecewise-affine warp absorbs the stretch).
  enum class Placement { Uniform, Fill } placement = Placement::Fill;
  ProcrustesOptions procrustes;
  // CoarseTopology::ray_smoothing of the topology built (docs/geometry.md,
  // "Ray directions").
  int ray_smoothing = kDefaultRaySmoothing;
  RayBase ray_base = kDefaultRayBase;
  // Whether the build and `encode` flip the edges to the face's Delaunay
  // (flip_to_surface, through flip_to_folder in encode_folder.h).
  bool surface_flips = true;
};

// Builds the topology from per-frame landmark pixels: Procrustes mean,
// Delaunay triangulation (cv::Subdiv2D) in the R x R image's space (with Fill
// placement the mean shape stretched per axis like the image, so the height
// image's texels see well-shaped triangles), removal of triangles outside the
// face and of boundary slivers, placement of the mean shape in the image.
// Triangles are local: adding or removing one landmark changes only the
// triangles around it. Landmarks not used by any triangle are marked in `used`.
// Throws hf::Error with fewer than 3 distinct landmarks.
CoarseTopology build_coarse_topology(const std::vector<MatX2f>& frames,
                                     const std::vector<ValidMask>& valid = {},
                                     const TopologyOptions& options = {});

// Same from an already computed mean shape (#L x 2 pixels). Landmarks with
// include(i) false (e.g. never tracked) are left out (marked unused); an empty
// `include` takes them all.
CoarseTopology triangulate_mean_shape(const MatX2f& mean_px, const TopologyOptions& options = {},
                                      const ValidMask& include = {});

// Flips the topology's interior edges toward the Delaunay condition on the
// face itself: `surface` holds the coarse vertices lifted to 3D in one or
// more frames (#V x 3 mm each, V = topology.num_landmarks()). The image's
// space stands for the face where the face looks at the cylinder's axis, not
// under the chin, which the texture foreshortens: there the image's Delaunay
// triangles are obtuse slivers on the face (largest angle 137-142 deg), and
// the level-of-detail grid inside them folds along the chin's lower edge in
// every frame (docs/geometry.md, "Topology"). An edge is flipped, the worst
// first, where
// - its two opposite angles on the face sum to more than 180 + min_gain_deg
//   in the median frame (the widest openings' filled landmarks are guesses:
//   a few frames must not decide; the margin leaves near-ties alone, so only
//   clear slivers change),
// - the new edge's two opposite angles sum to less than 180 + max_new_deg in
//   every frame (the jaw's widest opening must not fold along it; a bound
//   of 20 there blocked the very flips that mattered), and
// - both new triangles keep the image's orientation with a smallest image
//   angle of at least min_image_angle_deg (the height image must still
//   sample them).
// Triangles are left in the canonical order of triangulate_mean_shape.
// Deterministic. Returns the number of flips.
struct SurfaceFlipOptions {
  float min_gain_deg = 20.f;
  float max_new_deg = 40.f;
  float min_image_angle_deg = 4.f;
};
int flip_to_surface(CoarseTopology& topology, const std::vector<MatX3f>& surface,
                    const SurfaceFlipOptions& options = {});

// Each vertex's one-ring (its neighbours over the triangles, sorted).
std::vector<std::vector<int>> vertex_rings(const MatX3i& triangles, int num_vertices);

// Where vertex i's ring puts it in a frame: the least-squares affine map of
// the ring's mean positions onto their frame positions px, at i's mean
// position. False when the ring has fewer than 3 vertices or lies on a line.
bool predict_from_ring(const MatX2f& mean_px, const MatX2f& px, const std::vector<int>& ring, int i,
                       Eigen::Vector2f& out);

// The unfolding's rounds, shared by unfold_coarse_frame and
// unfold_lifted_frame (lift.h). Each round, every movable corner of a bad
// triangle gets a position from each proposal (computed from the positions
// before the round: Jacobi), one configuration per proposal, and the first
// configuration that is least bad is taken when it is less bad than now;
// until no triangle is bad, no configuration is better, or `rounds` have
// passed. `badness` flags each triangle (bad[t]) and returns how bad a
// configuration is: the bad triangles, then a depth that breaks ties
// (compared in that order). A proposal returns false where it has no
// position for corner i. Deterministic. Returns the bad triangles left;
// `bad` holds their flags.
using UnfoldBadness =
    std::function<std::pair<int, double>(const MatX2f& px, std::vector<char>& bad)>;
using UnfoldProposal = std::function<bool(const MatX2f& px, int i, Eigen::Vector2f& out)>;
int unfold_rounds(MatX2f& px, const MatX3i& triangles, const std::vector<char>& movable,
                  const UnfoldBadness& badness, const std::vector<UnfoldProposal>& proposals,
                  int rounds, std::vector<char>& bad);

// Turns back the coarse triangles a frame's landmarks fold over in the
// texture. Where the tracker lost a landmark for a while (a lip parting, the
// jaw dropping) it fills the landmark from its neighbours, and in the widest
// openings such fills can cross: a coarse triangle turns over, and the
// surface regenerated on it folds along all its edges. A triangle whose
// signed area in the frame is below `min_area_fraction` of its area in the
// mean shape (turned over or nearly flat) has its movable corners
// (movable[i]: landmark i was filled in this frame, not matched nor placed by
// a person) moved to where their one-ring neighbours put them (the
// least-squares affine map of the ring from the mean shape into the frame),
// in Jacobi rounds, each taken
// only when it leaves fewer (or less) folded triangles, until none is left
// or `rounds` have passed. Deterministic. Returns the triangles still folded
// (their indices into topology.triangles, ascending, in *left when given).
int unfold_coarse_frame(MatX2f& px, const CoarseTopology& topology,
                        const std::vector<char>& movable, float min_area_fraction = 0.25f,
                        int rounds = 50, std::vector<int>* left = nullptr);

// The face region of a scan in its texture (for TopologyOptions::coverage):
// its UV triangles (per-corner UVs to pixels) filled into a width x height
// CV_8UC1 mask (255 = covered), with the holes inside it (eyes, mouth,
// drop-outs) filled too, so only the outer border of the scan limits the
// coarse mesh. Triangles across the cylindrical seam are skipped.
cv::Mat scan_coverage(const Mesh& scan, int width, int height);

// Rasterises the triangles over the vertex positions `pos_px` (#L x 2, pixel
// convention of encoded_frame.h) into a width x height map: per texel centre,
// the covering triangle and its barycentrics. Used for the mean-shape image
// (pos = mean_img) and for inverse warps (pos = a frame's landmark pixels).
TexelMap rasterise_triangles(const MatX3i& triangles, const MatX2f& pos_px, int width, int height);

// The TexelMap of the mean-shape image (R x R, pos = topology.mean_img).
TexelMap build_texel_map(const CoarseTopology& topology);

// Barycentric coordinates of p in triangle (a, b, c); returns false when the
// triangle is degenerate.
bool barycentric_2d(const Eigen::Vector2f& p, const Eigen::Vector2f& a, const Eigen::Vector2f& b,
                    const Eigen::Vector2f& c, Eigen::Vector3f& out);

}  // namespace hf::geom
