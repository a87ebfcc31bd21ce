#pragma once
// Level-of-detail regeneration (paper section 3.3): a watertight mesh at any
// subdivision level L from a frame's coarse 3D mesh and its height image.
#include <opencv2/core.hpp>

#include "model/core/mesh.h"
#include "model/geom/encoded_frame.h"

namespace hf::geom {

// The LodGrid of a topology at level L (1..64 subdivisions per coarse edge):
// (L+1)(L+2)/2 samples per coarse triangle, shared on shared edges and
// corners; L^2 faces per coarse triangle, oriented like the coarse triangles.
// Only the topology's triangles (and mean_img / image_size for the uv) are
// read. Throws hf::Error for L outside 1..64.
LodGrid build_lod_grid(const CoarseTopology& topology, int level);

// Heights at the grid's nodes, sampled bilinearly from the R x R CV_32FC1
// height image (mm) at the nodes' uv: the paper's memory-saving variant stores
// only these. The height image should be filled outside the face (see
// HeightProcessOptions::fill_outside) so samples near the border do not mix in
// empty texels. Returns #P heights.
VecXf node_heights(const LodGrid& grid, const cv::Mat& height);

// The regenerated mesh: node = base + h * normal on the frame's coarse mesh
// (shape3d #L x 3 mm, its interpolated area-weighted vertex normals).
// Output Mesh: V #P x 3 mm in the frame's own coordinates, F = grid faces,
// UV #P x 2 into the mean-shape texture in OBJ convention (v up: v = 1 - y/R),
// FUV = F.
Mesh regenerate_mesh_from_nodes(const LodGrid& grid, const CoarseTopology& topology,
                                const MatX3f& shape3d, const VecXf& heights);

// Folded edges of a triangle mesh: edges shared by exactly two faces whose
// normals point more than 90 degrees apart (the mesh turns back on itself
// there: a crack in any renderer). Degenerate faces (zero area) count as not
// folded. Deterministic: no hashing, no threads.
int folded_edges(const MatX3f& V, const MatX3i& F);

// node_heights + regenerate_mesh_from_nodes.
Mesh regenerate_mesh(const LodGrid& grid, const CoarseTopology& topology, const MatX3f& shape3d,
                     const cv::Mat& height);

}  // namespace hf::geom
