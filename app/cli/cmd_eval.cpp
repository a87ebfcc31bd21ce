// heightface-cli eval: the model's evaluation curves, as a table and PNG plots.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/pca/evaluate.h"
#include "model/pca/model_io.h"
#include "model/pca/report.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli eval MODEL_DIR [-o PLOT_DIR] [--max-modes K] [--samples S] [--seed S]\n\n"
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
    "  -o PLOT_DIR     where the plots go (default MODEL_DIR/eval)\n"
    "  --max-modes K   curves up to K modes (default 30)\n"
    "  --samples S     specificity samples per mode count (default 200)\n"
    "  --seed S        specificity's random seed (default 1)\n";

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"-o", "--max-modes", "--samples", "--seed"}, {});
  if (a.positional().size() > 1) throw UsageError("eval takes one MODEL_DIR");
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
  if (g.json) {
    nlohmann::json j = pca::evaluation_json(ev);
    j["model"] = pca::model_summary_json(model);
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(f.string());
    j["plots"] = names;
    print_json(j.dump(2));
  } else if (!g.quiet) {
    std::printf("%s\n%s\nplots in %s\n", pca::model_summary(model).c_str(), pca::evaluation_table(ev).c_str(),
                plots.string().c_str());
  }
  return kOk;
}

const Command kCommand{"eval", "evaluate a model: compactness, generalisation, specificity", kHelp, &run, 40};

}  // namespace
}  // namespace hf::cli
