#include "model/export/truth_coverage.h"

#include <algorithm>
#include <cmath>

#include "model/core/error.h"
#include "model/export/frame_meshes.h"
#include "model/geom/height.h"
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
    const geom::ScanRayCaster surface(builder.frame(seq, j));
    FrameCoverage c;
    c.frame = f;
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
  for (const FrameCoverage& c : out.frames) {
    sum += c.fraction();
    if (c.fraction() < out.worst_fraction) {
      out.worst_fraction = c.fraction();
      out.worst_frame = c.frame;
    }
  }
  out.mean_fraction = sum / out.frames.size();
  out.median_mm = track::quantile(all, 0.5);
  out.p95_mm = track::quantile(all, 0.95);
  progress.step("measuring the truth points", 1.0);
  return out;
}

}  // namespace hf::exports
