#pragma once
// What the face renderer takes from an appearance model and a LOD grid, in
// engine terms (glm + images). Filled from the model's types in one place
// (engine/render/model_interop.h); the renderer never sees model/ structs.
#include <glm/glm.hpp>
#include <opencv2/core.hpp>
#include <vector>

namespace hf::engine {

// The model: mean plus K joint modes of shape, height and texture
// (f(b) = mean + sum_k b_k mode_k; Sidorov et al. 2007, section 4).
//   image_size     R: the mean-shape image space is R x R texels
//   triangles      #T coarse triangles, indices into the landmarks
//   mean_img       #L landmark positions in the mean-shape image, texels
//                  (origin at the top-left corner, texel centres at +0.5)
//   owner          R x R CV_32SC1: the coarse triangle covering each texel
//                  centre, -1 outside the face (geom::TexelMap::triangle,
//                  geom::build_texel_map: the one rasterisation rule)
//   mean_shape     #L coarse 3D shape, mm (model coordinates)
//   ray_smoothing  the topology's smoothing of the ray directions
//                  (geom::CoarseTopology::ray_smoothing, geom::ray_normal_stencil)
//   pn_base        the rays start on the coarse triangles' PN patches
//                  (geom::CoarseTopology::ray_base PnTriangles,
//                  geom::pn_triangle_point), not on the flat triangles
//   shape_modes    K x #L, mm per unit parameter
//   mean_height    R x R CV_32FC1 mm (0 outside the face and at masked texels)
//   height_modes   K x (R x R CV_32FC1), mm per unit parameter
//   mean_texture   R x R CV_32FC3 BGR in [0, 1]
//   texture_modes  K x (R x R CV_32FC3) per unit parameter
//   mask           R x R CV_8UC1, 255 = masked (inner mouth, eyes: left out
//                  of the model); may be empty. For display and editing.
//   substitute     R x R CV_32FC4 or empty: the masked texels' substitute
//                  (paper Figure 2) as a per-texel affine map of the
//                  synthesized values, texture' = a * texture + c,
//                  height' = height + offset, with (c.b, c.g, c.r, a) here and
//                  offset in substitute_height (R x R CV_32FC1). Identity
//                  (c = 0, a = 1, offset 0) outside the mask. The mean and
//                  mode images must then hold at masked texels the fill from
//                  their surroundings (a linear fill, so it follows the
//                  parameters); see model_interop.h.
//   sd             K standard deviations of the parameters (sqrt eigenvalues)
//   support        R x R CV_8UC1 or empty: non-zero where the mean or a mode
//                  image may be non-zero (the modelled texels and the
//                  masked ones that get a fill); everywhere else every image
//                  is 0, so the synthesis is 0 there and need not run.
//                  Empty: everywhere.
struct FaceData {
  int image_size = 0;
  std::vector<glm::ivec3> triangles;
  std::vector<glm::vec2> mean_img;
  cv::Mat owner;
  std::vector<glm::vec3> mean_shape;
  int ray_smoothing = 0;
  bool pn_base = false;
  std::vector<std::vector<glm::vec3>> shape_modes;
  cv::Mat mean_height;
  std::vector<cv::Mat> height_modes;
  cv::Mat mean_texture;
  std::vector<cv::Mat> texture_modes;
  cv::Mat mask;
  cv::Mat substitute, substitute_height;
  std::vector<float> sd;
  cv::Mat support;

  int num_modes() const { return static_cast<int>(shape_modes.size()); }
  int num_landmarks() const { return static_cast<int>(mean_shape.size()); }
};

// A level-of-detail grid (geom::LodGrid): per sample its owner coarse
// triangle, barycentrics there and uv in the mean-shape image ([0, 1], v
// down like image rows); faces index the samples.
struct GridData {
  int level = 1;
  std::vector<int> triangle;
  std::vector<glm::vec3> bary;
  std::vector<glm::vec2> uv;
  std::vector<glm::ivec3> faces;
};

}  // namespace hf::engine
