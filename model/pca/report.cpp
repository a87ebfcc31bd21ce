#include "model/pca/report.h"

#include <cstdio>

#include "model/core/atomic_file.h"
#include "model/pca/plot.h"

namespace hf::pca {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const cv::Scalar kShape(180, 90, 20), kHeight(40, 140, 230), kTexture(60, 160, 60);

json errors_json(const std::vector<BlockError>& v) {
  json a = json::array();
  for (const BlockError& e : v)
    a.push_back({{"shape_mm", e.shape_mm},
                 {"height_mm", e.height_mm},
                 {"texture_rms", e.texture},
                 {"texture_psnr_db", e.texture_psnr_db()}});
  return a;
}

std::vector<double> xs(const Evaluation& ev) { return {ev.modes.begin(), ev.modes.end()}; }

std::vector<double> pick(const std::vector<BlockError>& v, int which) {
  std::vector<double> out;
  for (const BlockError& e : v)
    out.push_back(which == 0 ? e.shape_mm : which == 1 ? e.height_mm : e.texture_psnr_db());
  return out;
}

std::vector<PlotPanel> error_panels(const Evaluation& ev, const std::vector<BlockError>& v,
                                    const std::string& what) {
  PlotPanel geo{what + ": geometry", "number of modes", "RMS error (mm)", {}, true};
  geo.series.push_back({"coarse shape", xs(ev), pick(v, 0), kShape});
  geo.series.push_back({"height", xs(ev), pick(v, 1), kHeight});
  PlotPanel tex{what + ": texture", "number of modes", "PSNR (dB)", {}, false};
  tex.series.push_back({"texture", xs(ev), pick(v, 2), kTexture});
  return {geo, tex};
}

}  // namespace

std::string model_summary(const AppearanceModel& m) {
  char buf[1024];
  double kept = m.all_eigenvalues.sum() > 0 ? m.eigenvalues.sum() / m.all_eigenvalues.sum() : 0.0;
  std::snprintf(
      buf, sizeof buf,
      "frames      %d (%.3g fps)\n"
      "landmarks   %d, triangles %d\n"
      "image       %d x %d, %d texels modelled (%.1f %%)\n"
      "modes       %d of %d, %.2f %% of the variance\n"
      "weights     shape %.4g, height %.4g, texture %.4g (%s)\n"
      "variance    shape %.4g mm^2, height %.4g mm^2, texture %.4g (per frame, unweighted)\n"
      "alignment   %s\n",
      m.num_frames(), m.fps, m.num_landmarks(), static_cast<int>(m.topology.triangles.rows()),
      m.image_size(), m.image_size(), m.num_texels(),
      100.0 * m.num_texels() / (static_cast<double>(m.image_size()) * m.image_size()),
      m.num_modes(), static_cast<int>(m.all_eigenvalues.size()), 100.0 * kept, m.weights.shape,
      m.weights.height, m.weights.texture,
      m.weighting == BlockWeighting::EqualVariance ? "equal variance" : "manual",
      m.block_variance[0], m.block_variance[1], m.block_variance[2],
      m.scaling == Scaling::Rigid ? "rigid" : "similarity");
  return buf;
}

json model_summary_json(const AppearanceModel& m) {
  return {
      {"frames", m.num_frames()},
      {"fps", m.fps},
      {"landmarks", m.num_landmarks()},
      {"triangles", m.topology.triangles.rows()},
      {"image_size", m.image_size()},
      {"texels", m.num_texels()},
      {"modes", m.num_modes()},
      {"rank", m.all_eigenvalues.size()},
      {"variance_kept",
       m.all_eigenvalues.sum() > 0 ? m.eigenvalues.sum() / m.all_eigenvalues.sum() : 0.0},
      {"block_weights",
       {{"shape", m.weights.shape}, {"height", m.weights.height}, {"texture", m.weights.texture}}},
      {"eigenvalues",
       std::vector<double>(m.eigenvalues.data(), m.eigenvalues.data() + m.eigenvalues.size())}};
}

std::string evaluation_table(const Evaluation& ev) {
  std::string out;
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "%5s %8s | %-26s | %-26s | %-26s\n%5s %8s | %8s %8s %8s | %8s %8s %8s | %8s %8s %8s\n", "",
      "", "generalisation (LOO)", "specificity", "reconstruction", "modes", "var %", "shape",
      "height", "PSNR", "shape", "height", "PSNR", "shape", "height", "PSNR");
  out += buf;
  std::snprintf(buf, sizeof buf, "%5s %8s | %8s %8s %8s | %8s %8s %8s | %8s %8s %8s\n", "", "",
                "mm", "mm", "dB", "mm", "mm", "dB", "mm", "mm", "dB");
  out += buf;
  for (size_t i = 0; i < ev.modes.size(); ++i) {
    const BlockError &g = ev.generalisation[i], &s = ev.specificity[i], &r = ev.reconstruction[i];
    std::snprintf(
        buf, sizeof buf, "%5d %8.2f | %8.3f %8.3f %8.2f | %8.3f %8.3f %8.2f | %8.3f %8.3f %8.2f\n",
        ev.modes[i], 100.0 * ev.compactness[i], g.shape_mm, g.height_mm, g.texture_psnr_db(),
        s.shape_mm, s.height_mm, s.texture_psnr_db(), r.shape_mm, r.height_mm, r.texture_psnr_db());
    out += buf;
  }
  return out;
}

json evaluation_json(const Evaluation& ev) {
  return {{"frames", ev.num_frames},
          {"modes", ev.modes},
          {"compactness", ev.compactness},
          {"generalisation", errors_json(ev.generalisation)},
          {"specificity", errors_json(ev.specificity)},
          {"reconstruction", errors_json(ev.reconstruction)}};
}

std::vector<fs::path> write_evaluation_plots(const Evaluation& ev, const fs::path& dir) {
  std::vector<fs::path> written;
  auto put = [&](const std::string& name, const std::vector<PlotPanel>& panels) {
    fs::path p = dir / name;
    write_image_atomic(p, draw_plot(panels));
    written.push_back(p);
  };
  std::vector<double> pct;
  for (double c : ev.compactness) pct.push_back(100.0 * c);
  PlotPanel comp{"compactness", "number of modes", "cumulative variance (%)", {}, true};
  comp.series.push_back({"variance explained", xs(ev), pct, kShape});
  put("compactness.png", {comp});
  put("generalisation.png", error_panels(ev, ev.generalisation, "generalisation (leave-one-out)"));
  put("specificity.png", error_panels(ev, ev.specificity, "specificity"));
  put("reconstruction.png", error_panels(ev, ev.reconstruction, "training reconstruction"));
  return written;
}

std::string surface_error_table(const std::vector<SurfaceError>& errors) {
  std::string out =
      "surface error against the clean surfaces (point to surface, mm)\n"
      "modes      RMS     mean      p95      max   points   worst frame, where (mm)\n";
  char buf[256];
  for (const SurfaceError& e : errors) {
    std::snprintf(buf, sizeof buf, "%5d %8.3f %8.3f %8.3f %8.3f %8ld   %5d (%.0f, %.0f, %.0f)\n",
                  e.modes, e.rms_mm, e.mean_mm, e.p95_mm, e.max_mm, e.points, e.worst_frame,
                  e.worst_at.x(), e.worst_at.y(), e.worst_at.z());
    out += buf;
  }
  return out;
}

json surface_errors_json(const std::vector<SurfaceError>& errors) {
  json a = json::array();
  for (const SurfaceError& e : errors)
    a.push_back({{"modes", e.modes},
                 {"rms_mm", e.rms_mm},
                 {"mean_mm", e.mean_mm},
                 {"p95_mm", e.p95_mm},
                 {"max_mm", e.max_mm},
                 {"points", e.points},
                 {"worst_frame", e.worst_frame},
                 {"worst_at_mm", {e.worst_at.x(), e.worst_at.y(), e.worst_at.z()}}});
  return a;
}

fs::path write_surface_plot(const std::vector<SurfaceError>& errors, const fs::path& dir) {
  PlotPanel p{
      "reconstruction against the clean surfaces", "number of modes", "error (mm)", {}, true};
  PlotSeries rms{"RMS", {}, {}, kShape}, p95{"95th percentile", {}, {}, kHeight};
  for (const SurfaceError& e : errors) {
    rms.x.push_back(e.modes), rms.y.push_back(e.rms_mm);
    p95.x.push_back(e.modes), p95.y.push_back(e.p95_mm);
  }
  p.series = {rms, p95};
  fs::path out = dir / "surface_error.png";
  write_image_atomic(out, draw_plot({p}));
  return out;
}

}  // namespace hf::pca
