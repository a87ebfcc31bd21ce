#pragma once
// Scanner-output simulation, a post-process of a generated cylindrical frame
// (mesh with cylindrical vt + its cylindrical texture, as hf::synth writes):
//  - make_atlas: an arbitrary UV atlas, as many scanners write: the surface is
//    cut into charts by the direction of its normals, each chart projected
//    orthographically onto its axis plane (split further where it would fold
//    over itself), packed into one square texture with gutters, and the
//    texture re-rendered into it;
//  - frontal_rig + render_camera: K calibrated pinhole cameras with mild lens
//    distortion in front of the face, each with its own exposure and colour
//    balance, imaging the textured mesh (the input of hf::ingest::fuse_cameras).
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/core/progress.h"
#include "model/ingest/cameras.h"

namespace hf::ingest {

struct AtlasLayoutOptions {
  int size = 1024;            // width = height of the atlas texture, px
  int gutter_px = 4;          // free texels around each chart (filled by dilation)
  float min_axis_dot = 0.2f;  // a face joins a chart only if its normal is this close to the axis
};

struct AtlasFrame {
  Mesh mesh;        // V, F of the input; UV / FUV the atlas (OBJ convention, per corner)
  cv::Mat texture;  // CV_8UC3, size x size
  int charts = 0;   // how many charts the layout has
};

// `mesh` must carry cylindrical UVs matching `cylindrical_texture` (CV_8UC3)
// for `cylinder`. Every atlas texel inside a chart takes the cylindrical
// texture's colour (bilinear) at the same surface point. Deterministic.
AtlasFrame make_atlas(const Mesh& mesh, const cv::Mat& cylindrical_texture,
                      const Cylinder& cylinder, const AtlasLayoutOptions& options = {});

struct RigOptions {
  int cameras = 3;                // K >= 1, spread over the yaw range
  cv::Size image_size{640, 640};  // px
  float distance_mm = 450.f;      // from the face centre
  float yaw_span_deg = 80.f;      // first to last camera, centred on the face
  float field_mm = 300.f;         // height of the face region that fills the image
  float distortion = 1.f;         // scales the default mild k1 k2 p1 p2 k3
  float exposure_spread = 1.f;    // scales the per-camera gain differences (0: all equal)
  std::uint64_t seed = 1;
};

// A simulated camera: its calibration (what cameras.json holds) and what the
// calibration does not know: the sensor's per-channel gains (B, G, R), which
// make colour balance between cameras necessary.
struct SimCamera {
  Camera camera;
  Eigen::Vector3f gain = Eigen::Vector3f::Ones();
};

// A frontal rig looking at `centre` (mm, world): cameras on an arc at
// `distance_mm` around the vertical axis through the centre, yaw from
// -span/2 to +span/2 (camera 0 on the subject's right, -x), slight alternating
// pitch. The middle camera (K odd) or camera K/2 has unit gains and is marked
// the colour reference; the others get per-channel gains within about +-15 %.
std::vector<SimCamera> frontal_rig(const Eigen::Vector3f& centre, const RigOptions& options = {});

// Renders camera `camera`'s image of `mesh` (cylindrical UVs, texture
// `cylindrical_texture` CV_8UC3): z-buffered, the corners projected through
// the full lens model, colours sampled bilinearly, scaled by the camera's
// simulated gains, `background` where no surface is seen. CV_8UC3, camera size.
cv::Mat render_camera(const Mesh& mesh, const cv::Mat& cylindrical_texture, const SimCamera& camera,
                      const cv::Scalar& background = cv::Scalar(40, 40, 40));

enum class ScanVariant {
  Atlas,   // frames with an atlas texture ("texture_projection": "atlas")
  Cameras  // frames without texture + K camera images + cameras.json ("cameras")
};

struct VariantOptions {
  ScanVariant variant = ScanVariant::Atlas;
  int atlas_size = 0;  // atlas texture size, px; 0: the cylindrical texture's size
  int gutter_px = 4;
  RigOptions rig;  // cameras: K, image size, ...; the image size 0 x 0 means
                   // 1.25 x the texture size
};

struct VariantSummary {
  int frames = 0;
  int min_charts = 0, max_charts = 0;  // atlas
  int cameras = 0;
};

// Rewrites, in place, a cylindrical scan folder with ground truth (as
// hf::synth::generate writes it) as the atlas or the camera variant of the
// same capture (docs/scan-format-cameras.md): every frame's true cylindrical
// texture moves to ground_truth/frame_XXXX_cylindrical.png (the clean
// surfaces' .mtl then name it); atlas: frame_XXXX.obj gets per-corner atlas
// vt and frame_XXXX.png the atlas texture, landmarks.json and mask.png move
// onto frame 0's atlas; cameras: frame_XXXX.obj loses its vt and texture,
// frame_XXXX_camK.png are the rig's images, cameras.json its calibration, and
// sequence.json says "cameras" with the "texture_size" to fuse into
// (landmarks and mask stay on the cylindrical texture). ground_truth/
// points.json keeps cylindrical texture pixels. Throws hf::Error.
VariantSummary rewrite_scan_variant(const std::filesystem::path& dir, const VariantOptions& options,
                                    const Progress& progress = no_progress());

}  // namespace hf::ingest
