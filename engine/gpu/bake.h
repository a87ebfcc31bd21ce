#pragma once
// The paper's GPU height baking (Sidorov et al. 2007, section 3.2): for each
// coarse triangle, a camera at its barycentre looking along its normal
// renders the scan, and the depth buffer read back gives the heights.
//
// Here the camera of triangle t is the affine ("sheared orthographic") map
// that sends a 3D point X = P0 + s e1 + u e2 + d n to the mean-shape image
// pixel q0 + s (q1 - q0) + u (q2 - q0) at depth d: its pixels are exactly the
// texels of t, its rays run along t's normal n, and one render gives every
// texel's signed distance from the triangle's plane to the scan. The
// fragment depth is |d| / bound, so the depth test keeps the nearest hit on
// either side (the CPU path casts both ways and keeps the nearer hit too),
// and geometry beyond +-bound is clipped. A texel is written only by the
// triangle that owns it in the TexelMap.
//
// The difference from the CPU reference (geom::bake_heights): rays along the
// triangle's flat normal instead of the interpolated vertex normal (see
// docs/gpu-baking.md for the measured effect), and the vertex normals are the
// paper's (CoarseTopology::ray_smoothing 0): the smoothed ray directions of
// new topologies turn farther from the flat normals. The pipeline bakes on
// the CPU.
#include <opencv2/core.hpp>

#include "engine/gl/objects.h"
#include "engine/gl/shader.h"
#include "model/core/mesh.h"
#include "model/geom/encoded_frame.h"

namespace hf::engine {

struct GpuHeightOptions {
  float bound_mm = 25.f;  // farthest hit accepted on either side (as geom::HeightOptions)
};

// Heights as geom::HeightImage: height R x R CV_32FC1 mm (0 where missing or
// outside), missing R x R CV_8UC1 (255 inside the face where nothing was hit).
struct GpuHeightImage {
  cv::Mat height;
  cv::Mat missing;
};

class HeightBaker {
 public:
  // R x R output. Needs a current GL 3.3 context.
  explicit HeightBaker(int size);

  // Uploads a scan (positions only); kept until the next call.
  void set_scan(const Mesh& scan);

  // Bakes the current scan over the frame's coarse mesh:
  //   topology   triangles and mean_img (texels of the R x R image)
  //   texel_map  R x R: the owner triangle of each texel centre (-1 outside)
  //   shape3d    #L x 3 the frame's coarse landmarks, mm
  GpuHeightImage bake(const geom::CoarseTopology& topology, const geom::TexelMap& texel_map,
                      const MatX3f& shape3d, const GpuHeightOptions& options = {});

 private:
  int size_;
  Texture color_, depth_;
  Framebuffer fb_;
  Program prog_;
  Buffer vb_, ib_;
  VertexArray vao_;
  int scan_indices_ = 0;
};

}  // namespace hf::engine
