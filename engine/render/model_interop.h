#pragma once
// The one place where the model's types become the renderer's: an
// appearance model (model/pca) to FaceData, a LOD grid (model/geom) to
// GridData. Everything else in engine/render sees only engine types.
#include "engine/render/face_data.h"
#include "engine/render/scan_view.h"
#include "model/scan/mesh.h"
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

GridData grid_from_lod(const geom::LodGrid& grid);

// A scan frame's mesh and texture (CV_8UC3 BGR) for the scan view: corners
// unindexed, area-weighted vertex normals, OBJ's v-up uv flipped to v down.
// A mesh without uv gets uv 0 (the texture's corner colour).
ScanMeshData scan_mesh_from_frame(const Mesh& mesh, const cv::Mat& texture);

}  // namespace hf::engine
