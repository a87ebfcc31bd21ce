#pragma once
// Atlas reprojection (docs/scan-format.md "texture_projection": "atlas"): a frame whose
// texture coordinates are an arbitrary UV atlas, as many scanners write, is
// turned into the cylindrical texture and cylindrical vt the rest of the
// pipeline expects. The GPU path is engine/ingest/atlas_gl.h; both agree.
#include <opencv2/core.hpp>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/scan/scan_folder.h"

namespace hf::ingest {

enum class HoleFill {
  None,     // texels no triangle covers stay black
  PushPull  // they take a smooth extension of the covered ones (no dark rims
            // when later stages sample near a hole)
};

struct AtlasOptions {
  HoleFill fill = HoleFill::PushPull;
};

struct CylindricalFrame {
  Mesh mesh;        // V, F as given; UV / FUV cylindrical (see with_cylindrical_uv)
  cv::Mat texture;  // CV_8UC3 BGR, the requested size
  cv::Mat covered;  // CV_8UC1, 255 where a triangle of the mesh was sampled
};

// What every atlas reprojection (this CPU one, the engine's GPU one) needs:
// texture coordinates on the mesh and an 8-bit colour atlas. Throws hf::Error
// saying what to do otherwise.
void check_atlas_input(const Mesh& mesh, const cv::Mat& atlas_texture);

// Rasterises every triangle of `mesh` in cylindrical (u, v) space (a
// `size` texture; outermost layer wins) and gives each covered texel the
// colour of `atlas_texture` (CV_8UC3) at the same surface point, found by
// interpolating the triangle's atlas UVs (OBJ convention) with the texel's
// barycentric coordinates and sampling bilinearly. Triangles that straddle the
// u seam are handled (see with_cylindrical_uv).
// Throws hf::Error when the mesh has no texture coordinates.
CylindricalFrame reproject_atlas(const Mesh& mesh, const cv::Mat& atlas_texture,
                                 const Cylinder& cylinder, cv::Size size,
                                 const AtlasOptions& options = {});

// The pipeline's entry point: when `info.projection` is Atlas, replaces
// frame.mesh's UVs and frame.texture by their cylindrical versions, `size`
// texels (an empty size keeps the frame's texture size). Does nothing for a
// cylindrical sequence. Throws hf::Error naming the frame's files.
void to_cylindrical(Frame& frame, const SequenceInfo& info, cv::Size size = cv::Size(),
                    const AtlasOptions& options = {});

}  // namespace hf::ingest
