#include "model/export/truth_coverage.h"

#include <algorithm>
#include <cmath>

#include "model/core/error.h"
#include "model/export/frame_meshes.h"
#include "model/geom/height.h"
#include "model/geom/lod.h"
#include "model/scan/mesh_io.h"
#include "model/track/track.h"

namespace hf::exports {

TruthCoverage truth_coverage(const pca::AppearanceModel& model, const GroundTruthPoints& truth,
                             const TruthCoverageOptions& o, const Progress& progress) {
  const gltf::ParamSequence seq = gltf::training_sequence(model, o.modes);
  FrameMeshOptions mo;
  mo.lod = o.lod;
  mo.modes = o.modes;
  mo.posed = true;
  FrameMeshBuilder builder(model, static_cast<int>(seq.params.cols()), mo);
  // Points farther than this are only "not covered": the query stops there.
  const float reach = std::max(50.0f, 10.0f * o.threshold_mm);
  TruthCoverage out;
  std::vector<float> all;
  const int N = model.num_frames(), stride = std::max(1, o.frame_stride);
  for (int j = 0; j < N; j += stride) {
    progress.step("measuring the truth points", static_cast<double>(j) / N);
    const int f = model.frames[j].frame;
    if (f < 0 || f >= static_cast<int>(truth.xyz.size())) continue;
    const Mesh mesh = builder.frame(seq, j);
    const geom::ScanRayCaster surface(mesh);
    FrameCoverage c;
    c.frame = f;
    c.folded = geom::folded_edges(mesh.V, mesh.F);
    if (j < static_cast<int>(o.clean.size())) {
      const Mesh clean = read_obj(o.clean[static_cast<size_t>(j)]).mesh;
      c.truth_folded = geom::folded_edges(clean.V, clean.F);
    }
    std::vector<float> d;
    for (size_t i = 0; i < truth.xyz[f].size(); ++i) {
      const auto& p = truth.xyz[f][i];
      if (!p) continue;
      const float x = surface.distance(*p, reach);
      d.push_back(std::isfinite(x) ? x : reach);
      ++c.visible;
      if (d.back() <= o.threshold_mm)
        ++c.covered;
      else
        c.uncovered.push_back(static_cast<int>(i));
    }
    if (c.visible == 0) continue;
    c.median_mm = track::quantile(d, 0.5);
    c.p95_mm = track::quantile(d, 0.95);
    all.insert(all.end(), d.begin(), d.end());
    out.frames.push_back(c);
  }
  if (out.frames.empty())
    throw Error(
        "truth coverage: no training frame has visible truth points (points.json of "
        "another sequence, or none)");
  out.worst_fraction = 2.0;
  double sum = 0.0;
  int with_truth = 0;
  for (const FrameCoverage& c : out.frames) {
    sum += c.fraction();
    out.mean_folded += c.folded;
    if (c.folded > out.worst_folded || out.worst_folded_frame < 0) {
      out.worst_folded = c.folded;
      out.worst_folded_frame = c.frame;
    }
    if (c.truth_folded >= 0) {
      ++with_truth;
      out.mean_truth_folded += c.truth_folded;
      out.frames_above_truth += c.folded > c.truth_folded;
    }
    if (c.fraction() < out.worst_fraction) {
      out.worst_fraction = c.fraction();
      out.worst_frame = c.frame;
    }
  }
  out.mean_fraction = sum / out.frames.size();
  out.mean_folded /= static_cast<double>(out.frames.size());
  if (with_truth) out.mean_truth_folded /= with_truth;
  out.median_mm = track::quantile(all, 0.5);
  out.p95_mm = track::quantile(all, 0.95);
  progress.step("measuring the truth points", 1.0);
  return out;
}

}  // namespace hf::exports
