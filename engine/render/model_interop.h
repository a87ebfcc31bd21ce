#pragma once
// The one place where the model's types become the renderer's: an
// appearance model (model/pca) to FaceData, a LOD grid (model/geom) to
// GridData. Everything else in engine/render sees only engine types.
#include "engine/render/face_data.h"
#include "engine/render/scan_view.h"
#include "model/core/mesh.h"
#include "model/geom/encoded_frame.h"
#include "model/geom/mask.h"
#include "model/pca/appearance_model.h"

namespace hf::engine {

// The renderer's view of a model: mean and mode images of height and
// texture (pca::mean_*_image / mode_*_image), shape modes per landmark,
// sd = sqrt(eigenvalues), and the mask's substitute (geom::substitute_masked,
// paper Figure 2) in the renderer's linear form: every mean and mode image
// gets its masked regions harmonically filled from their borders exactly as
// geom::substitute_masked fills a synthesized image (the fill is linear, so
// filling each term equals filling the sum), and the rest of the substitute
// (the mouth's set-back and fade, the eyeball's bulge and colours) becomes
// the per-texel affine map of FaceData::substitute, found by evaluating
// geom::substitute_masked on constant images. The mm-per-texel scale is the mean
// shape's, per image axis (geom::mm_per_texel_xy; the image is filled per axis).
FaceData face_data_from_model(const pca::AppearanceModel& model,
                              const geom::SubstituteOptions& substitute = {});

// For a model read in steps (pca::read_model_start: no mode images yet):
// face_data_from_model without the mode images (height_modes and
// texture_modes left empty; shape modes, sd, mean images, mask and
// substitute as face_data_from_model gives them), for a renderer whose mode
// layers are streamed in with FaceRenderer::upload_mode. `fill` is the
// model's prepared masked fill (model.masked_fill, checked with
// pca::masked_fill_matches); empty when the model has no masked texels.
FaceData face_data_without_modes(const pca::AppearanceModel& model, const pca::MaskedFill& fill);

// One layer of the renderer's texture array from mode k's texel vectors
// (pca::read_model_mode's layout: `texture` 3M floats BGR, `height` M floats,
// in the order of model.texels): R x R CV_32FC4 (b, g, r, height mm), zero
// outside the modelled texels, the masked fill's column k + 1 at masked
// texels: the values face_data_from_model's mode images give the renderer.
cv::Mat face_mode_layer(const pca::AppearanceModel& model, const pca::MaskedFill& fill, int k,
                        const float* texture, const float* height);

GridData grid_from_lod(const geom::LodGrid& grid);

// A scan frame's mesh and texture (CV_8UC3 BGR) for the scan view: corners
// unindexed, area-weighted vertex normals, OBJ's v-up uv flipped to v down.
// A mesh without uv gets uv 0 (the texture's corner colour).
ScanMeshData scan_mesh_from_frame(const Mesh& mesh, const cv::Mat& texture);

}  // namespace hf::engine
