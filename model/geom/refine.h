#pragma once
// Geometry-aware refinement of the coarse mesh: extra coarse vertices where
// the surface stands far from the coarse triangles.
//
// The landmarks are spread evenly over the texture, so nothing puts a coarse
// vertex on the tip of the nose, in the corners of the eyes or under the
// nostrils. There the scan stands 10 mm and more off the coarse triangles, and
// rays along the interpolated normals of neighbouring texels cross before they
// reach the surface: the regenerated mesh folds over itself (thin dark cracks
// along the nose in any renderer). Heights that large also cost the model
// variance it has to spend on the coarse mesh's own error.
//
// The fix keeps the paper's representation: a few "Steiner" vertices, each a
// fixed barycentric combination of the corners of the coarse triangle it was
// placed in. In every frame its pixel position is that same combination of
// the corners' pixels (it moves with the piecewise-affine warp), and it is
// lifted to 3D through the scan like a landmark, so it lies on the surface and
// the height there is zero. They are chosen where the median |height| over a
// few sample frames is largest, away from the mask, the border and each
// other, round by round until the heights are small or the budget is spent.
// They are not tracked and have no name: the tracks file and the landmark
// editor never see them; the model's coarse vertices are the landmarks
// followed by them.
#include <opencv2/core.hpp>
#include <vector>

#include "model/core/mesh.h"
#include "model/geom/coarse.h"
#include "model/geom/encode.h"

namespace hf::geom {

struct RefineOptions {
  // Steiner vertices in all (0: no refinement). Off by default: on one build
  // of its test (clang, -O1) the vertices it chose made the folds worse
  // (73 -> 395 instead of 60 -> 29), so the choice is not yet robust.
  int max_vertices = 0;
  int per_round = 12;  // at most this many per round
  int rounds = 5;
  float min_height_mm = 2.5f;  // stop when the median |height| is below this everywhere
  // Least distance to any other coarse vertex, x median coarse edge, where
  // the height is min_height_mm; where it is h, that times sqrt(min_height_mm / h)
  // (at least 0.35 of it): the nose tip takes vertices closer together.
  float spacing = 0.6f;
  int image_size = 160;  // R of the refinement's mean-shape images (cheap encodes)
};

// A scan frame the refinement measures heights on.
struct RefineSample {
  const Mesh* scan = nullptr;
  const cv::Mat* texture = nullptr;
  int frame = 0;  // index into the per-frame pixel arrays
};

struct Refinement {
  std::vector<MatX2f> px;  // per frame, (#L + added) x 2: the landmarks, then the Steiner vertices
  // added x #L: each Steiner vertex's pixel position is weights.row(s) times a
  // frame's landmark pixels (rows sum to 1). Kept by the pipeline so that a
  // rebuild after a hand correction reuses the same vertices (apply_steiner).
  Eigen::MatrixXf weights;
  int added = 0;
  int rounds = 0;
  float max_height_before_mm = 0;  // largest median |height| before and after
  float max_height_after_mm = 0;
};

// Adds Steiner vertices to `px` (per frame, #L x 2 texture pixels, every frame
// the same landmarks). `topology` are the options the pipeline triangulates
// with (its image_size is replaced by options.image_size here); `encode` its
// encoding options (the mask is carried from `scan_mask`, frame 0's mask.png,
// may be empty). `samples` must not be empty. Throws hf::Error as
// build_coarse_topology and encode_frame do.
Refinement refine_coarse_vertices(const std::vector<MatX2f>& px,
                                  const std::vector<RefineSample>& samples,
                                  const cv::Mat& scan_mask, const TopologyOptions& topology,
                                  const EncodeOptions& encode, const RefineOptions& options = {});

// The Steiner vertices of `weights` (S x #L) appended to each frame's
// landmark pixels (#L x 2). Throws hf::Error when the sizes differ.
std::vector<MatX2f> apply_steiner(const std::vector<MatX2f>& px, const Eigen::MatrixXf& weights);

}  // namespace hf::geom
