#pragma once
// The shared representations of the geometry stage (docs/design.md): the coarse
// topology on the mean 2D shape, the mean-shape image space, one frame encoded
// in it, and the level-of-detail grid. Produced by model/geom, consumed by
// model/pca, the engine and the exporter. This header is the single place
// these types live.
//
// Pixel convention (everywhere in hf::geom): continuous pixel coordinates with
// the origin at the top-left corner of the image, x right, y down; texel
// (row i, column j) covers [j, j+1) x [i, i+1) and its centre is
// (j + 0.5, i + 0.5). This is the convention of landmarks.json and of the
// cylindrical projection (pixel = u * width). OpenCV's remap/warp functions put
// pixel centres on integers: subtract 0.5 when handing coordinates to them.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/core/mesh.h"

namespace hf::geom {

using VecXi = Eigen::VectorXi;
using VecXf = Eigen::VectorXf;
// Per-landmark validity in one frame (true = tracked); an empty array means
// every landmark is valid.
using ValidMask = Eigen::Array<bool, Eigen::Dynamic, 1>;

// Fixed topology of the coarse mesh, shared by every frame.
//   triangles  #T x 3 indices into the landmarks, counter-clockwise as the
//              image is viewed (y down): cross((b-a),(c-a)) < 0 in pixel
//              coordinates, so that lifted 3D triangles of a frontal face have
//              normals toward +z (outward).
//   mean_px    #L x 2 mean 2D shape, texture pixels of the source textures
//              (Procrustes mean, expressed in the pose of the reference frame)
//   image_size R: the mean-shape image space is R x R texels
//   mean_img   #L x 2 the mean shape placed in the R x R image (texel units):
//              mean_img = mean_px .* img_scale + img_offset (per axis)
//   used       #L true when the landmark is a vertex of some kept triangle
//   ray_smoothing  how many times the ray directions (the vertex normals
//              heights are measured along) are averaged with their
//              neighbours' (geom::ray_normal_stencil); 0, the paper's
//              area-weighted vertex normals, for topologies written before
//   ray_base   where the rays start (geom::base_and_normal): on the flat
//              coarse triangles (Linear, the paper's; topologies written
//              before) or on their PN-triangle patches (PnTriangles: the cubic
//              patch of each triangle's corners and ray directions, continuous
//              across edges), which stand nearer the face
enum class RayBase { Linear, PnTriangles };
// "linear" / "pn", as topology.json and the model's topology write them.
inline const char* to_string(RayBase b) { return b == RayBase::Linear ? "linear" : "pn"; }
// Parses those names; false for anything else.
inline bool ray_base_from_string(const std::string& s, RayBase* out) {
  if (s != "linear" && s != "pn") return false;
  *out = s == "linear" ? RayBase::Linear : RayBase::PnTriangles;
  return true;
}

struct CoarseTopology {
  MatX3i triangles;
  MatX2f mean_px;
  int image_size = 512;
  MatX2f mean_img;
  Eigen::Vector2f img_scale = Eigen::Vector2f::Ones();
  Eigen::Vector2f img_offset = Eigen::Vector2f::Zero();
  ValidMask used;
  int ray_smoothing = 0;
  RayBase ray_base = RayBase::Linear;

  int num_landmarks() const { return static_cast<int>(mean_px.rows()); }
  int num_triangles() const { return static_cast<int>(triangles.rows()); }
};

// Per texel of the R x R mean-shape image: which coarse triangle covers its
// centre and the barycentric coordinates there (triangle -1: outside the face,
// barycentric 0).
struct TexelMap {
  int size = 0;
  cv::Mat triangle;     // CV_32SC1, R x R
  cv::Mat barycentric;  // CV_32FC3, R x R (b0, b1, b2), weights of the triangle's corners
};

// How a landmark's 3D position was found in a frame.
enum class LiftStatus : std::uint8_t {
  OnSurface,   // inside a scan triangle in texture space: exact barycentric lift
  InHole,      // in a hole of the scan: fitted from the surrounding surface
  NotTracked,  // lost by the tracker in this frame: its pixel position was predicted
               // from its neighbours, then lifted
  OffScan,     // filled in this frame and moved off the scan in 3D, where its lift
               // turned a coarse triangle over on the face (unturn_in_3d, lift.h)
};

// One scan frame in the mean-shape image space.
//   shape3d  #L x 3 the coarse landmarks lifted to 3D, mm (the frame's own pose)
//   px       #L x 2 the landmark pixels used (tracked, or predicted where lost)
//   status   #L how each landmark was lifted
//   texture  R x R CV_32FC3 BGR in [0, 1], shape-free (warped to the mean shape)
//   height   R x R CV_32FC1 signed elevation along the coarse normal, mm,
//            after processing (inpainted, optionally denoised); 0 outside the face
//            unless the options fill it
//   missing  R x R CV_8UC1, 255 where no height was found before inpainting
//            (inside the face only)
//   mask     R x R CV_8UC1, 255 = leave out of the model (empty when no mask)
struct EncodedFrame {
  int frame = 0;
  MatX3f shape3d;
  MatX2f px;
  std::vector<LiftStatus> status;
  cv::Mat texture;
  cv::Mat height;
  cv::Mat missing;
  cv::Mat mask;
};

// Level-of-detail grid (docs/design.md): for level L (1..64 subdivisions of every
// coarse edge), the sample points of every coarse triangle, shared on shared
// coarse edges and corners (so a regenerated mesh has no cracks), and the
// grid's triangles (L^2 per coarse triangle). Every consumer (CPU
// regeneration, GPU renderer, glTF export) evaluates the same grid.
//   triangle  #P one coarse triangle containing the sample (its "owner")
//   bary      #P x 3 barycentric coordinates in the owner triangle
//   uv        #P x 2 position in the mean-shape image, normalised to [0, 1]
//             (x / R, y / R; y down like the image rows: row 0 is v = 0)
//   faces     #F x 3 indices into the samples, same orientation as the coarse
//             triangles
//   face_triangle #F the coarse triangle each face lies in
struct LodGrid {
  int level = 1;
  VecXi triangle;
  MatX3f bary;
  MatX2f uv;
  MatX3i faces;
  VecXi face_triangle;

  int num_points() const { return static_cast<int>(triangle.size()); }
  int num_faces() const { return static_cast<int>(faces.rows()); }
};

}  // namespace hf::geom
