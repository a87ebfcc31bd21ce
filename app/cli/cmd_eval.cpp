// heightface-cli eval: the model's evaluation curves, as a table and PNG plots.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli/cli.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/export/truth_coverage.h"
#include "model/pca/evaluate.h"
#include "model/pca/model_io.h"
#include "model/pca/oracle.h"
#include "model/pca/plot.h"
#include "model/pca/report.h"
#include "model/pca/surface_eval.h"
#include "model/scan/ground_truth.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli eval MODEL_DIR [SCAN_DIR] [-o PLOT_DIR] [--max-modes K] [--samples S]\n"
    "                           [--seed S] [--lod L] [--stride N]\n\n"
    "Evaluates an appearance model from its training Gram matrices (gram.bin):\n"
    "  compactness     cumulative fraction of the variance against the number of modes\n"
    "  generalisation  leave-one-out: RMS error of each training frame reconstructed\n"
    "                  by a model built without it\n"
    "  specificity     random parameter vectors (b ~ N(0, eigenvalues)) against the\n"
    "                  nearest training frame\n"
    "  reconstruction  RMS error of the training frames' own reconstruction\n"
    "each for the coarse shape (mm, aligned), the heights (mm) and the texture (PSNR\n"
    "over the unmasked texels, peak 1). Prints a table and writes compactness.png,\n"
    "generalisation.png, specificity.png and reconstruction.png.\n\n"
    "With SCAN_DIR (a folder with the generator's ground_truth/frame_*_clean.obj),\n"
    "also the reconstruction error of the training frames against their clean\n"
    "surfaces: each frame regenerated from its parameters and pose at LOD level L,\n"
    "every vertex measured to the clean surface (point to surface, mm; vertices on\n"
    "masked texels skipped), for several numbers of modes (surface_error.png).\n\n"
    "  -o PLOT_DIR     where the plots go (default MODEL_DIR/eval)\n"
    "  --max-modes K   curves up to K modes (default 30)\n"
    "  --samples S     specificity samples per mode count (default 200)\n"
    "  --seed S        specificity's random seed (default 1)\n"
    "  --lod L         LOD level of the regenerated surfaces (default 8)\n"
    "  --stride N      measure every N-th training frame against its surface (default 1)\n"
    "  --coverage-lod L  with ground_truth/points.json: every visible truth point of\n"
    "                  each training frame measured to that frame's exported surface\n"
    "                  (export --meshes at LOD L, default 16); prints the fraction\n"
    "                  within 1 mm per frame (worst, mean) and plots it\n"
    "                  (truth_coverage.png), and the folded edges of the same surfaces\n"
    "                  against the clean surfaces' (folds.png)\n";

// The fraction of visible truth points each frame's surface covers, against the frame.
std::filesystem::path write_coverage_plot(const exports::TruthCoverage& c,
                                          const exports::TruthCoverageOptions& o,
                                          const std::filesystem::path& dir) {
  pca::PlotPanel p{
      "truth points within 1 mm of the model's surface (LOD " + std::to_string(o.lod) + ")",
      "scan frame",
      "covered (%)",
      {},
      false};  // the axis spans the data: the differences near 95 % are what matter
  pca::PlotSeries s{"covered", {}, {}, cv::Scalar(200, 80, 30)};
  pca::PlotSeries goal{"95 %", {}, {}, cv::Scalar(60, 60, 220)};
  for (const auto& f : c.frames) {
    s.x.push_back(f.frame), s.y.push_back(100.0 * f.fraction());
    goal.x.push_back(f.frame), goal.y.push_back(95.0);
  }
  p.series = {s, goal};
  const std::filesystem::path out = dir / "truth_coverage.png";
  write_image_atomic(out, pca::draw_plot({p}));
  return out;
}

// The folded edges of each frame's surface against its clean surface's: the
// frames above the truth are where the landmarks need a look.
std::filesystem::path write_folds_plot(const exports::TruthCoverage& c,
                                       const exports::TruthCoverageOptions& o,
                                       const std::filesystem::path& dir) {
  pca::PlotPanel p{"folded edges of the model's surface (LOD " + std::to_string(o.lod) + ")",
                   "scan frame",
                   "folded edges",
                   {},
                   true};
  pca::PlotSeries s{"model", {}, {}, cv::Scalar(200, 80, 30)};
  pca::PlotSeries truth{"clean surface", {}, {}, cv::Scalar(60, 160, 60)};
  for (const auto& f : c.frames) {
    s.x.push_back(f.frame), s.y.push_back(f.folded);
    if (f.truth_folded >= 0) truth.x.push_back(f.frame), truth.y.push_back(f.truth_folded);
  }
  p.series = {s};
  if (!truth.x.empty()) p.series.push_back(truth);
  const std::filesystem::path out = dir / "folds.png";
  write_image_atomic(out, pca::draw_plot({p}));
  return out;
}

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"-o", "--max-modes", "--samples", "--seed", "--lod", "--stride", "--coverage-lod"},
         {});
  if (a.positional().size() > 2) throw UsageError("eval takes MODEL_DIR and an optional SCAN_DIR");
  std::string dir = a.positional_at(0, "MODEL_DIR");
  pca::EvalOptions o;
  o.max_modes = a.get_int("--max-modes", o.max_modes);
  o.samples = a.get_int("--samples", o.samples);
  o.seed = static_cast<std::uint64_t>(a.get_int("--seed", static_cast<int>(o.seed)));
  if (o.max_modes < 1) throw UsageError("--max-modes must be at least 1");
  if (o.samples < 1) throw UsageError("--samples must be at least 1");
  std::filesystem::path plots = a.get_or("-o", (std::filesystem::path(dir) / "eval").string());

  pca::AppearanceModel model = pca::load_model(dir);
  pca::Evaluation ev = pca::evaluate(model, o, make_progress(g));
  finish_progress(g);
  std::vector<std::filesystem::path> files = pca::write_evaluation_plots(ev, plots);

  std::vector<pca::SurfaceError> surf;
  std::vector<pca::OracleError> oracle;
  std::optional<exports::TruthCoverage> coverage;
  exports::TruthCoverageOptions co;
  std::vector<std::string> truth_names;
  if (a.positional().size() == 2) {
    std::filesystem::path scan = a.positional()[1];
    std::vector<std::filesystem::path> clean = pca::clean_surface_files(scan);
    if (clean.empty())
      throw Error(scan.string() +
                  ": no ground_truth/frame_*_clean.obj; the surface error needs a generated " +
                  "scan folder's clean surfaces");
    pca::SurfaceEvalOptions so;
    so.lod_level = a.get_int("--lod", so.lod_level);
    so.frame_stride = a.get_int("--stride", so.frame_stride);
    if (so.lod_level < 1 || so.lod_level > 64) throw UsageError("--lod must be between 1 and 64");
    if (so.frame_stride < 1) throw UsageError("--stride must be at least 1");
    for (int k : {0, 1, 2, 5, 10, 20, 40})
      if (k < model.num_modes()) so.modes.push_back(k);
    so.modes.push_back(model.num_modes());
    surf = pca::surface_errors(model, clean, so, make_progress(g));
    finish_progress(g);
    files.push_back(pca::write_surface_plot(surf, plots));
    std::filesystem::path pts = scan / "ground_truth" / "points.json";
    if (std::filesystem::exists(pts)) {
      std::vector<int> ks;
      for (const auto& e : surf) ks.push_back(e.modes);
      const GroundTruthPoints truth = read_ground_truth_points(pts);
      truth_names = truth.names;
      oracle = pca::oracle_point_errors(truth, ks, model.scaling);
      co.lod = a.get_int("--coverage-lod", co.lod);
      if (co.lod < 1 || co.lod > 64) throw UsageError("--coverage-lod must be between 1 and 64");
      co.frame_stride = so.frame_stride;
      co.clean = clean;
      coverage = exports::truth_coverage(model, truth, co, make_progress(g));
      finish_progress(g);
      files.push_back(write_coverage_plot(*coverage, co, plots));
      files.push_back(write_folds_plot(*coverage, co, plots));
    }
  }
  if (g.json) {
    nlohmann::json j = pca::evaluation_json(ev);
    j["model"] = pca::model_summary_json(model);
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(f.string());
    j["plots"] = names;
    if (!surf.empty()) j["surface_error"] = pca::surface_errors_json(surf);
    for (size_t i = 0; i < oracle.size(); ++i) {
      j["surface_error"][i]["oracle_rms_mm"] = oracle[i].rms_mm;
      j["surface_error"][i]["ratio_to_oracle"] = surf[i].rms_mm / oracle[i].rms_mm;
    }
    if (coverage) {
      nlohmann::json frames = nlohmann::json::array();
      for (const auto& c : coverage->frames) {
        std::vector<std::string> names;
        for (int i : c.uncovered)
          names.push_back(i < static_cast<int>(truth_names.size()) ? truth_names[i]
                                                                   : std::to_string(i));
        frames.push_back({{"frame", c.frame},
                          {"visible", c.visible},
                          {"covered", c.covered},
                          {"median_mm", c.median_mm},
                          {"p95_mm", c.p95_mm},
                          {"uncovered", names},
                          {"folded_edges", c.folded},
                          {"truth_folded_edges", c.truth_folded}});
      }
      j["truth_coverage"] = {{"lod", co.lod},
                             {"threshold_mm", co.threshold_mm},
                             {"worst_fraction", coverage->worst_fraction},
                             {"worst_frame", coverage->worst_frame},
                             {"mean_fraction", coverage->mean_fraction},
                             {"median_mm", coverage->median_mm},
                             {"p95_mm", coverage->p95_mm},
                             {"mean_folded_edges", coverage->mean_folded},
                             {"worst_folded_edges", coverage->worst_folded},
                             {"worst_folded_frame", coverage->worst_folded_frame},
                             {"mean_truth_folded_edges", coverage->mean_truth_folded},
                             {"frames_above_truth_folds", coverage->frames_above_truth},
                             {"frames", frames}};
    }
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf("%s\n%s\n", pca::model_summary(model).c_str(), pca::evaluation_table(ev).c_str());
    if (!surf.empty()) std::printf("%s\n", pca::surface_error_table(surf).c_str());
    if (!oracle.empty()) {
      std::printf(
          "oracle: PCA of the true correspondences (ground_truth/points.json), same alignment\n"
          "modes  oracle RMS   ours RMS   ratio\n");
      for (size_t i = 0; i < oracle.size(); ++i)
        std::printf("%5d %11.3f %10.3f %7.2f\n", oracle[i].modes, oracle[i].rms_mm, surf[i].rms_mm,
                    surf[i].rms_mm / oracle[i].rms_mm);
      std::printf("\n");
    }
    if (coverage)
      std::printf(
          "truth points within 1 mm of the model's surface (LOD %d, as export --meshes), per "
          "frame:\n  worst %.1f %% (frame %d), mean %.1f %%; distances median %.3f mm, p95 "
          "%.3f mm\n\n",
          co.lod, 100.0 * coverage->worst_fraction, coverage->worst_frame,
          100.0 * coverage->mean_fraction, coverage->median_mm, coverage->p95_mm);
    if (coverage)
      std::printf(
          "folded edges (two faces more than 90 deg apart) of the same surfaces, per frame:\n"
          "  mean %.1f, worst %d (frame %d); the clean surfaces' mean %.1f; frames folding "
          "more than their clean surface: %d of %zu\n\n",
          coverage->mean_folded, coverage->worst_folded, coverage->worst_folded_frame,
          coverage->mean_truth_folded, coverage->frames_above_truth, coverage->frames.size());
    std::printf("plots in %s\n", plots.string().c_str());
  }
  return kOk;
}

const Command kCommand{"eval", "evaluate a model: compactness, generalisation, specificity", kHelp,
                       &run, 40};

}  // namespace
}  // namespace hf::cli
