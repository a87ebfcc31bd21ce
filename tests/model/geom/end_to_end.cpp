// The geometry stage on generated scans (model/synth): frames encoded with the
// true material-point pixels as landmarks, rebuilt at a moderate LOD and
// compared with the clean surface; shape-free textures compared across frames.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "model/geom/coarse.h"
#include "model/geom/encode.h"
#include "model/geom/lod.h"
#include "model/geom/mask.h"
#include "model/geom/warp.h"
#include "model/scan/ground_truth.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "tests/helpers.h"

using namespace hf;
using namespace hf::geom;

namespace {

double percentile(std::vector<float> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

}  // namespace

TEST_CASE(
    "encode end to end: generated frames rebuild to their clean surface and share one texture",
    "[geom][encode][synth]") {
  const auto& dir = hf::test::small_synth_sequence();
  ScanFolder folder(dir);
  GroundTruthPoints gt = read_ground_truth_points(dir / "ground_truth" / "points.json");
  const int F = folder.num_frames();
  const int P = static_cast<int>(gt.names.size());
  REQUIRE(F >= 3);
  REQUIRE(P > 50);
  std::vector<MatX2f> px(F, MatX2f::Zero(P, 2));
  std::vector<ValidMask> valid(F, ValidMask::Constant(P, false));
  for (int f = 0; f < F; ++f)
    for (int p = 0; p < P; ++p)
      if (gt.uv_px[f][p]) {
        valid[f](p) = true;
        px[f].row(p) = gt.uv_px[f][p]->transpose();
      }

  Frame f0 = folder.read_frame(0);
  TopologyOptions topt;
  topt.image_size = 256;
  topt.coverage = scan_coverage(f0.mesh, f0.texture.cols, f0.texture.rows);
  CoarseTopology topo = build_coarse_topology(px, valid, topt);
  TexelMap map = build_texel_map(topo);
  REQUIRE(topo.num_triangles() > 100);
  EncodeOptions eo;
  eo.mask =
      carry_mask(folder.read_mask(), map, topo, complete_landmarks(px[0], valid[0], topo.mean_px));
  REQUIRE(cv::countNonZero(eo.mask) > 0);
  const int R = topo.image_size;
  LodGrid grid = build_lod_grid(topo, 8);

  std::vector<EncodedFrame> encoded;
  for (int f : {0, F / 2, F - 1}) {
    Frame fr = folder.read_frame(f);
    EncodedFrame enc = encode_frame(fr.mesh, fr.texture, px[f], topo, map, eo, valid[f]);
    Mesh m = regenerate_mesh(grid, topo, enc.shape3d, enc.height);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d_clean.obj", fr.files.number);
    ScanRayCaster clean(read_obj(dir / "ground_truth" / name).mesh);
    std::vector<float> all, measured;
    // Point-to-surface distances at the faces' centroids (between the nodes,
    // so facet error counts), over the unmasked face.
    for (int q = 0; q < m.num_faces(); ++q) {
      Eigen::Vector2f uv = Eigen::Vector2f::Zero();
      Eigen::Vector3f c = Eigen::Vector3f::Zero();
      for (int k = 0; k < 3; ++k) {
        uv += grid.uv.row(m.F(q, k)).transpose() / 3.f;
        c += m.V.row(m.F(q, k)).transpose() / 3.f;
      }
      const int x = std::min(R - 1, static_cast<int>(uv.x() * R));
      const int y = std::min(R - 1, static_cast<int>(uv.y() * R));
      if (eo.mask.at<uint8_t>(y, x)) continue;
      const float d = std::min(clean.distance(c, 20.f), 20.f);
      all.push_back(d);
      if (!enc.missing.at<uint8_t>(y, x)) measured.push_back(d);
    }
    std::vector<float> scan_d;
    for (int v = 0; v < fr.mesh.num_vertices(); ++v)
      scan_d.push_back(std::min(clean.distance(fr.mesh.V.row(v).transpose(), 20.f), 20.f));
    auto rms = [](const std::vector<float>& v) {
      double s = 0;
      for (float x : v) s += x * x;
      return std::sqrt(s / v.size());
    };
    INFO("frame " << f << ": median " << percentile(all, 0.5) << " p95 " << percentile(all, 0.95)
                  << " rms(measured) " << rms(measured) << " scan rms " << rms(scan_d));
    REQUIRE(all.size() > 1000);
    CHECK(percentile(all, 0.5) < 0.3);
    CHECK(percentile(all, 0.95) < 0.6);
    CHECK(rms(measured) < 1.5 * rms(scan_d));
    encoded.push_back(std::move(enc));
  }

  // The skin texture moves with the surface: shape-free textures agree.
  cv::Mat inner = (map.triangle >= 0) & (eo.mask == 0);
  cv::erode(inner, inner, cv::Mat(), cv::Point(-1, -1), 2);
  auto residual = [&](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    cv::Scalar m = cv::mean(d, inner);
    return (m[0] + m[1] + m[2]) / 3;
  };
  // Control: the last frame warped with frame 0's landmarks (no correspondence).
  Frame last = folder.read_frame(F - 1);
  cv::Mat wrong =
      warp_to_mean(last.texture, map, topo, complete_landmarks(px[0], valid[0], topo.mean_px));
  const double good = residual(encoded[2].texture, encoded[0].texture);
  const double bad = residual(wrong, encoded[0].texture);
  INFO("texture residual " << good << " vs " << bad << " without correspondence");
  CHECK(good < 0.02);
  CHECK(good < 0.5 * bad);
}
