#pragma once
// The masked texels' renderer data (pca::MaskedFill, appearance_model.h):
// prepared when the model is built, stored in the model folder, used by the
// renderer (engine::face_data_from_model) to draw the substitutes of the
// inner mouth and the eyes (paper Figure 2) without redoing the fills.
#include <opencv2/core.hpp>

#include "model/core/progress.h"
#include "model/geom/mask.h"
#include "model/pca/appearance_model.h"

namespace hf::pca {

// The way prepare_masked_fill computes (model.json masked_fill.version): a
// stored fill of another version is ignored when the model is read (and
// computed afresh when the model is shown), so a change here never draws a
// stale substitute. Bump it whenever the fill or the substitute changes.
inline constexpr int kMaskedFillVersion = 1;

// Prepares the masked fill of `model` for its mask and `options`. The regions
// are geom::mask_regions of the mask inside the face (texel map triangle >= 0:
// the inner mouth, the eyes); the masked texels beyond the face's border band
// (model_mask) belong to no region and keep 0 with no substitute. Then: the
// harmonic fill of the mean and of every mode's height and texture image at
// the regions' texels, exactly as geom::substitute_masked fills a synthesised
// image (every region in turn, every channel alone; the fill is linear, so
// filling each term equals filling their sum up to the solver's tolerance),
// and the affine substitute map found by evaluating geom::substitute_masked on
// constant images (0 and 1). The mm-per-texel scale is the mean shape's, per
// image axis (geom::mm_per_texel_xy). A model without a mask or without regions gives a
// prepared fill with no texels. CPU cost: (K + 1) * 4 + 8 harmonic fills of the
// R x R image per region. Progress stage "renderer data".
MaskedFill prepare_masked_fill(const AppearanceModel& model,
                               const geom::SubstituteOptions& options = {},
                               const Progress& progress = no_progress());

// Whether `fill` was prepared for this model's mask (same size, same masked
// texels), mode count and these options.
bool masked_fill_matches(const MaskedFill& fill, const AppearanceModel& model,
                         const geom::SubstituteOptions& options);

// model.masked_fill when it matches (masked_fill_matches), else a freshly
// prepared one (the slow path for old model folders and edited masks).
MaskedFill masked_fill_for(const AppearanceModel& model,
                           const geom::SubstituteOptions& options = {});

// Writes column `column` of the fill (0: the mean, k + 1: mode k) into the
// image's texels: height R x R CV_32FC1, texture R x R CV_32FC3 (either may
// be empty to skip it).
void apply_masked_fill(const MaskedFill& fill, int column, cv::Mat& height, cv::Mat& texture);

// The substitute as R x R images: colour CV_32FC4 (c_b, c_g, c_r, a) and
// height offset CV_32FC1; identity (0, 0, 0, 1) and 0 outside the fill's texels.
void substitute_maps(const MaskedFill& fill, int image_size, cv::Mat& colour,
                     cv::Mat& height_offset);

// Field-by-field equality of two SubstituteOptions.
bool same_substitute_options(const geom::SubstituteOptions& a, const geom::SubstituteOptions& b);

}  // namespace hf::pca
