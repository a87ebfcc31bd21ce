#pragma once
// Heights that keep the regenerated surface from folding over itself.
//
// A rebuilt point is base + h * N on the coarse mesh (surface.h). Where the
// scan stands far off the coarse triangles and turns sharply (the nose
// bridge, the alar creases, the lips), the surface sampled along the rays
// bends by more than 90 degrees between neighbouring samples: two adjacent
// triangles of the regenerated mesh face away from each other, a thin dark
// crack in any renderer. The smoothed ray directions (ray_normal_stencil)
// keep the rays from crossing; what is left is relaxed here, in the heights,
// so that every renderer (the CPU regeneration, the GPU renderer) draws the
// same untangled surface.
#include <opencv2/core.hpp>

#include "model/geom/encoded_frame.h"

namespace hf::geom {

struct UntangleOptions {
  // Up to this many rounds of relaxation (0: none). 30 rounds of the
  // four-neighbour mean: built models of the realistic performance folded
  // less than their clean surfaces on average (seed 7501: 12.4 -> 10.1
  // folded edges a frame with 10 rounds, the clean surfaces 10.6; 7601:
  // 10.1 -> 9.2, clean 9.6). With max_average_step 2, 80 (docs/geometry.md,
  // "The relaxation averaged at the step a fold is seen at").
  int rounds = 80;
  // A texel is folded where the rebuilt surface, sampled every s texels
  // (s = 1, 2, 4, 8), bends by more than this between two neighbouring
  // triangles of the fan around it.
  float max_bend_deg = 80.f;
  // A texel folded first at step s takes the mean of its neighbours along
  // a cross of arms min(s, max_average_step) texels long: a fold seen only
  // at step 2 or more spans texels whose four nearest neighbours fold with
  // them, and their mean moves it about a texel a round. 2: on ten
  // generated sequences (eight realistic, two gentle, 120 and 60 frames at
  // 512^2) the built models fold 3-24 % less a frame and have 105 -> 91
  // realistic frames above their clean surfaces, for 0.001-0.002 mm more
  // surface RMS (docs/geometry.md). Averaging the four texels at step s
  // alone, or up to step 4 or 8, folded a little less and cost more (0.02
  // mm at step 8).
  int max_average_step = 2;
};

// Relaxes the heights where the rebuilt surface folds: each round, every
// folded texel inside the face (texel_map.triangle >= 0) takes the mean of
// its neighbours' heights along a cross whose arms reach the finest step it
// folds at (at most max_average_step texels): a Jacobi step from the
// previous round's heights, every texel on its own, so deterministic, the
// same in every build within rounding. Stops when no texel is folded. The
// texels just outside the face next to a folded texel (read by the bilinear
// samples at the face's border) take their four nearest neighbours' mean;
// the rest of the outside is left. `height` R x R CV_32FC1 mm, measured
// along ray_normals(topology, shape3d). Returns the number of folded texels
// summed over the rounds.
int relax_folds(cv::Mat& height, const CoarseTopology& topology, const TexelMap& texel_map,
                const MatX3f& shape3d, const UntangleOptions& options = {});

}  // namespace hf::geom
