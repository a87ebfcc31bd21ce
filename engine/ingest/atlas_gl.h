#pragma once
// The GPU path of atlas reprojection: the same result as the CPU reference
// hf::ingest::reproject_atlas (model/ingest/atlas.h), drawn by GL. Each scan
// triangle is rasterised at its cylindrical (u, v) position (triangles across
// the u seam drawn on both sides of the image), the depth test keeps the
// outermost layer, and the fragment samples the atlas texture bilinearly
// (GL_LINEAR, clamp to edge) at the interpolated atlas UV.
#include <opencv2/core.hpp>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/ingest/atlas.h"

namespace hf::engine {

// Needs a current GL 3.3+ context (engine/gl/context.h). `mesh` with atlas
// UVs (OBJ convention), `atlas_texture` CV_8UC3; returns the cylindrical
// frame of `size` texels: cylindrical UVs, texture, coverage; holes filled as
// `options.fill` says (on the CPU). Throws hf::Error when the mesh has no
// UVs, or the atlas is larger than GL_MAX_TEXTURE_SIZE.
ingest::CylindricalFrame reproject_atlas_gpu(const Mesh& mesh, const cv::Mat& atlas_texture,
                                             const Cylinder& cylinder, cv::Size size,
                                             const ingest::AtlasOptions& options = {});

}  // namespace hf::engine
