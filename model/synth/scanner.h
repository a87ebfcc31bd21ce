#pragma once
// The simulated scanner: every frame the deformed surface is sampled afresh
// in cylindrical (u, v) space with jittered, uneven density, triangulated by
// Delaunay in (u, v), and loses what a frontal three-camera rig loses: the
// eyes, the inner mouth, surface the cameras see at grazing angles, and
// random drop-outs; each vertex gets noise along the surface normal.
#include <cstdint>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/synth/head.h"
#include "model/synth/raster.h"

namespace hf::synth {

struct ScanOptions {
  int vertices = 20000;      // approximate vertex count
  float noise_mm = 0.15f;    // standard deviation along the normal
  bool random_holes = true;  // drop-outs beyond eyes and mouth
};

// Material regions a scanner never captures, decided on the rest surface.
// True inside the eye openings (lids' slit) and the mouth's cavity.
bool is_eye_hole(const Anatomy& an, const Eigen::Vector3f& rest);
// The lip contact band of the closed mouth (the inner mouth on frame 0's texture).
bool is_lip_band(const Anatomy& an, const Eigen::Vector3f& rest);

// Scans one frame. `V`, `N`: deformed positions and unit normals of `head`;
// `r`: its cylindrical raster (any resolution; finer gives exacter sampling).
// Returns the noisy mesh with per-vertex cylindrical UVs (OBJ convention).
Mesh scan_frame(const Head& head, const MatX3f& V, const MatX3f& N, const CylRaster& r,
                const ScanOptions& options, std::uint64_t frame_seed);

}  // namespace hf::synth
