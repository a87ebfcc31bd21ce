#pragma once
// Multi-camera texture fusion: a frame given as a mesh without texture plus
// the images of several calibrated cameras (cameras.json) becomes one
// cylindrical texture, as the scanner of the paper (Sidorov et al. 2007, sec. 2)
// combines its cameras.
//
// For each cylindrical texel the surface point (rasterise_cylindrical) is
// projected into every camera; a camera sees it when the point passes that
// camera's depth test (a CPU z-buffer of the mesh). Its weight is the product
// of three ramps in [0, 1]: viewing angle (cosine between the normal and the
// direction to the camera), distance to the image border, and distance to the
// silhouette / depth discontinuities in that camera. Cameras are colour-
// balanced by a per-camera, per-channel gain estimated on the texels they see
// together (Brown & Lowe's gain compensation, in the log domain, anchored at
// the colour-reference camera), then blended by multi-band blending (Burt &
// Adelson 1983; Brown & Lowe 2007): a Laplacian pyramid of each camera's
// reprojection, combined per band with Gaussian-pyramid-smoothed winner-
// takes-all weights, so fine detail comes from the best camera and
// low-frequency transitions are spread wide enough not to show.
#include <opencv2/core.hpp>
#include <vector>

#include "model/core/cylinder.h"
#include "model/core/mesh.h"
#include "model/core/progress.h"
#include "model/ingest/atlas.h"
#include "model/ingest/cameras.h"

namespace hf::ingest {

enum class ColourBalance { None, GainPerChannel };
enum class Blend {
  MultiBand,        // Laplacian-pyramid blending of the best-camera masks (default)
  WeightedAverage,  // per texel, the normalised-weight average (feathering)
  BestCamera        // per texel, the camera of largest weight (a baseline: shows seams)
};

struct FusionOptions {
  float min_cos = 0.15f;            // views more grazing than this (about 81 deg) get no weight
  float angle_power = 1.5f;         // weight ~ ((cos - min_cos) / (1 - min_cos))^power
  float border_px = 20.f;           // weight ramps from 0 at the image border to 1 here
  float silhouette_px = 10.f;       // likewise from the silhouette / depth edges
  float depth_edge_mm = 4.f;        // a depth jump larger than this between neighbours is an edge
  float depth_tolerance_mm = 1.5f;  // visibility: z <= depth map + this + 0.5 % of z
  ColourBalance balance = ColourBalance::GainPerChannel;
  Blend blend = Blend::MultiBand;
  int levels = 5;                      // pyramid levels (fewer for small textures)
  HoleFill fill = HoleFill::PushPull;  // texels no camera sees
};

struct FusedFrame {
  Mesh mesh;                           // V, F as given; cylindrical UV / FUV
  cv::Mat texture;                     // CV_8UC3 BGR
  cv::Mat covered;                     // CV_8UC1, 255 where the mesh covers the texel
  cv::Mat seen;                        // CV_8UC1, 255 where at least one camera sees it
  std::vector<Eigen::Vector3f> gains;  // per camera (B, G, R), as applied
  std::vector<cv::Mat> weights;        // per camera CV_32FC1 weight in [0, 1], texture size
  int reference = 0;                   // the camera whose colours were kept
};

// `images[i]` (CV_8UC3) is camera `cameras[i]`'s view of the surface `mesh`.
// `size` is the cylindrical texture's size. The colour reference is the
// camera flagged colour_reference in cameras.json, else the one with the
// largest total weight. Throws hf::Error on an image whose size does not
// match its calibration.
FusedFrame fuse_cameras(const Mesh& mesh, const std::vector<Camera>& cameras,
                        const std::vector<cv::Mat>& images, const Cylinder& cylinder, cv::Size size,
                        const FusionOptions& options = {},
                        const Progress& progress = no_progress());

}  // namespace hf::ingest
