#pragma once
// Masks (paper section 3.4, Figure 2): mask.png carried into the mean-shape
// image, and the substitutes drawn in the masked regions when a face is
// synthesised: a dark cavity set back behind the lips for the inner mouth, an
// eyeball (spherical bulge; sclera, iris, pupil) for the eyes.
#include <opencv2/core.hpp>
#include <vector>

#include "model/geom/encoded_frame.h"

namespace hf::geom {

// mask.png (frame 0's texture space, CV_8UC1, non-zero = leave out of the
// model) carried to the R x R mean-shape image through frame 0's warp
// (px0: frame 0's landmark pixels). A texel is masked when the bilinear mask
// value there is at least half; texels outside the face are never masked.
// Returns R x R CV_8UC1 (255 = masked).
cv::Mat carry_mask(const cv::Mat& mask_frame0, const TexelMap& texel_map,
                   const CoarseTopology& topology, const MatX2f& px0);

// The texels of a frame's texture (CV_8UC1/3/4) where no surface projects:
// scanners and generators fill them with one flat colour, black or near
// black, found as the median of the image's border pixels (within 2 levels a
// channel). Returns CV_8UC1, 255 = background; empty when the border is not
// mostly one colour (the texture has no background).
cv::Mat background_texels(const cv::Mat& texture);

// Where a frame's texture is covered by the scan: the texels that are not
// background (background_texels), closed over small gaps and with specks
// removed. CV_8UC1, 255 = face; all of it when the texture has no background.
// The tracker seeds in frame 0's; the encoder fills the shape-free texture
// outside a frame's own.
cv::Mat face_region(const cv::Mat& texture);

enum class MaskRegionKind { Mouth, Eye };

// One connected masked region of the mean-shape image.
struct MaskRegion {
  MaskRegionKind kind = MaskRegionKind::Mouth;
  cv::Mat pixels;          // R x R CV_8UC1, 255 inside the region
  Eigen::Vector2f centre;  // centroid, texel units (pixel convention)
  float radius = 0;        // sqrt(area / pi), texels
  cv::Rect box;
};

// Splits a mean-shape mask into regions (components under `min_texels` are
// ignored) and names them: with three or more, the lowest is the mouth and the
// others eyes; with two side by side, both eyes, else the lower is the mouth;
// a single one is the mouth when its centroid is in the lower half of the face
// (texel_map coverage), an eye otherwise.
std::vector<MaskRegion> mask_regions(const cv::Mat& mask, const TexelMap& texel_map,
                                     int min_texels = 10);

// SubstituteOptions::max_slope of substitutes prepared before it existed.
inline constexpr float kUnboundedSlope = 1e6f;

struct SubstituteOptions {
  // Inner mouth: the lips' surface (harmonic fill from the region's border)
  // pushed back along the normal by `mouth_depth_mm`, reached `mouth_ramp_px`
  // texels inside the border or farther (max_slope); texture fades to
  // `mouth_colour` over `mouth_ramp_px`.
  float mouth_depth_mm = 6.f;
  float mouth_ramp_px = 6.f;
  // The substituted surfaces never slope more than this (mm per mm) against
  // the fill they are added to: the inner mouth deepens and the eyeballs rise
  // no faster, so a thin region (a closed mouth, a narrow eye) stays shallow.
  // Two walls steeper than 45 degrees meeting in a thin mouth fold the surface
  // over (issue 17); 0.8 keeps them under 40.
  float max_slope = 0.8f;
  cv::Vec3f mouth_colour{0.05f, 0.04f, 0.12f};  // BGR, a dark red-brown cavity
  // Eyes: a sphere of radius `eyeball_radius_mm` capped at the region's
  // equivalent circle (bulge over the eyelids' fill), faded in from the
  // border (max_slope: an eye narrower than the circle has no step at its
  // lids), sclera / iris / pupil discs about
  // the centroid (fractions of the region's radius), shaded near the lids.
  float eyeball_radius_mm = 12.f;
  float iris_fraction = 0.55f;
  float pupil_fraction = 0.22f;
  cv::Vec3f sclera_colour{0.82f, 0.86f, 0.90f};
  cv::Vec3f iris_colour{0.16f, 0.30f, 0.42f};
  cv::Vec3f pupil_colour{0.03f, 0.03f, 0.03f};
  float lid_shadow_px = 3.f;
};

// Substitutes the masked regions of a synthesised (or encoded) face in place:
// height R x R CV_32FC1 mm, texture R x R CV_32FC3 BGR [0, 1] (either may be
// empty to skip it). mm_per_texel converts texel distances to mm (see
// geom::mm_per_texel in surface.h).
void substitute_masked(cv::Mat& height, cv::Mat& texture, const std::vector<MaskRegion>& regions,
                       float mm_per_texel, const SubstituteOptions& options = {});

// The same with a scale per image axis (geom::mm_per_texel_xy), so eyes stay
// round in mm on an image filled per axis.
void substitute_masked(cv::Mat& height, cv::Mat& texture, const std::vector<MaskRegion>& regions,
                       const Eigen::Vector2f& mm_per_texel_xy,
                       const SubstituteOptions& options = {});

}  // namespace hf::geom
