#pragma once
// Folded edges of the exact regeneration of a generated sequence against its
// true surface, frame by frame (the fold test and bench_geom): the
// generator's material points seen in every frame, thinned to `landmarks`
// like the tracker's set, as the coarse landmarks; every frame encoded at
// R x R and regenerated at each level; folds counted by geom::folded_edges
// on the regenerated mesh and on the frame's clean ground-truth mesh.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "model/geom/coarse.h"
#include "model/geom/encode.h"
#include "model/geom/height.h"
#include "model/geom/lod.h"
#include "model/geom/mask.h"
#include "model/scan/ground_truth.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "model/track/seed.h"

namespace hf::geom::test {

struct FoldCount {
  int frame = 0;                 // index in the folder
  int truth = 0;                 // folded edges of the clean surface
  std::vector<int> regenerated;  // per level
  std::vector<double> rms_mm;    // per level: face centroids to the clean surface, unmasked face
};

struct FoldSetup {
  int landmarks = 100;
  int image_size = 256;
  int ray_smoothing = kDefaultRaySmoothing;
  RayBase ray_base = kDefaultRayBase;
  std::vector<int> levels{8, 16, 32};
  bool surface_error = false;                 // also the rms distance to the clean surface (slower)
  int frame_step = 1;                         // every n-th frame only
  UntangleOptions untangle;                   // of the encoding (the default: EncodeOptions')
  float bound_mm = HeightOptions{}.bound_mm;  // of the height baking
  // Non-empty: frame debug_frame's folds drawn on its height image, per level.
  std::filesystem::path debug_dir;
  int debug_frame = 0;
};

inline std::vector<FoldCount> count_folds(const std::filesystem::path& dir, const FoldSetup& s) {
  ScanFolder folder(dir);
  const GroundTruthPoints gt = read_ground_truth_points(dir / "ground_truth" / "points.json");
  const int F = folder.num_frames();
  std::vector<int> all;
  for (int p = 0; p < static_cast<int>(gt.names.size()); ++p) {
    bool seen = true;
    for (int f = 0; f < F; ++f) seen = seen && gt.uv_px[f][p].has_value();
    if (seen) all.push_back(p);
  }
  std::vector<Eigen::Vector2f> pts0;
  for (int p : all) pts0.push_back(*gt.uv_px[0][p]);
  const std::vector<int> pick =
      track::thin_by_spacing(pts0, std::vector<float>(pts0.size(), 0.f), {}, s.landmarks);
  const int L = static_cast<int>(pick.size());
  std::vector<MatX2f> px(F, MatX2f(L, 2));
  for (int f = 0; f < F; ++f)
    for (int l = 0; l < L; ++l) px[f].row(l) = gt.uv_px[f][all[pick[l]]]->transpose();
  TopologyOptions topt;
  topt.image_size = s.image_size;
  topt.ray_smoothing = s.ray_smoothing;
  topt.ray_base = s.ray_base;
  const CoarseTopology topo = build_coarse_topology(px, {}, topt);
  const TexelMap tm = build_texel_map(topo);
  EncodeOptions eo;
  eo.untangle = s.untangle;
  eo.height.bound_mm = s.bound_mm;
  eo.mask = carry_mask(folder.read_mask(), tm, topo, px[0]);
  std::vector<LodGrid> grids;
  for (int level : s.levels) grids.push_back(build_lod_grid(topo, level));
  std::vector<FoldCount> out;
  for (int f = 0; f < F; f += std::max(1, s.frame_step)) {
    const Frame frame = folder.read_frame(f);
    const EncodedFrame e = encode_frame(frame.mesh, frame.texture, px[f], topo, tm, eo);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d_clean.obj", frame.files.number);
    const Mesh clean = read_obj(dir / "ground_truth" / name).mesh;
    FoldCount c;
    c.frame = f;
    c.truth = folded_edges(clean.V, clean.F);
    std::unique_ptr<ScanRayCaster> caster;
    if (s.surface_error) caster = std::make_unique<ScanRayCaster>(clean);
    for (const LodGrid& g : grids) {
      const Mesh m = regenerate_mesh(g, topo, e.shape3d, e.height);
      c.regenerated.push_back(folded_edges(m.V, m.F));
      if (!s.debug_dir.empty() && f == s.debug_frame) {
        cv::Mat img;
        cv::normalize(e.height, img, 0, 255, cv::NORM_MINMAX, CV_8U);
        cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
        if (!eo.mask.empty()) img.setTo(cv::Scalar(120, 60, 60), eo.mask);
        // Texels whose ray missed the scan (their heights filled): green.
        if (!e.missing.empty()) {
          cv::Mat green(img.size(), img.type(), cv::Scalar(40, 160, 40)), tinted;
          cv::addWeighted(img, 0.6, green, 0.4, 0.0, tinted);
          tinted.copyTo(img, e.missing);
        }
        // The folded edges: faces whose neighbour across an edge points away.
        const int R = topo.image_size;
        std::vector<Eigen::Vector3f> n(static_cast<size_t>(m.num_faces()));
        for (int t = 0; t < m.num_faces(); ++t)
          n[t] = (m.V.row(m.F(t, 1)) - m.V.row(m.F(t, 0)))
                     .transpose()
                     .cross((m.V.row(m.F(t, 2)) - m.V.row(m.F(t, 0))).transpose());
        std::map<std::pair<int, int>, int> first;
        for (int t = 0; t < m.num_faces(); ++t)
          for (int k = 0; k < 3; ++k) {
            const int a = m.F(t, k), b = m.F(t, (k + 1) % 3);
            auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = first.find(key);
            if (it == first.end())
              first[key] = t;
            else if (n[it->second].dot(n[t]) < 0) {
              const float u = 0.5f * (g.uv(a, 0) + g.uv(b, 0)) * R,
                          v = 0.5f * (g.uv(a, 1) + g.uv(b, 1)) * R;
              cv::circle(img, cv::Point(static_cast<int>(u), static_cast<int>(v)), 1,
                         cv::Scalar(0, 0, 255), -1);
            }
          }
        cv::imwrite((s.debug_dir / ("folds_L" + std::to_string(g.level) + "_s" +
                                    std::to_string(s.ray_smoothing) + ".png"))
                        .string(),
                    img);
      }
      if (!caster) continue;
      double sum = 0;
      int n = 0;
      const int R = topo.image_size;
      for (int t = 0; t < m.num_faces(); ++t) {
        Eigen::Vector2f uv = Eigen::Vector2f::Zero();
        Eigen::Vector3f ctr = Eigen::Vector3f::Zero();
        for (int k = 0; k < 3; ++k) {
          uv += g.uv.row(m.F(t, k)).transpose() / 3.f;
          ctr += m.V.row(m.F(t, k)).transpose() / 3.f;
        }
        const int x = std::min(R - 1, static_cast<int>(uv.x() * R)),
                  y = std::min(R - 1, static_cast<int>(uv.y() * R));
        if (!eo.mask.empty() && eo.mask.at<uint8_t>(y, x)) continue;
        const double d = std::min(caster->distance(ctr, 20.f), 20.f);
        sum += d * d;
        ++n;
      }
      c.rms_mm.push_back(std::sqrt(sum / std::max(1, n)));
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace hf::geom::test
