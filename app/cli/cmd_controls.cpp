// heightface-cli controls: the model's local controls (model/pca/local_controls.h),
// each with its region, locality and size, and how well they reproduce the
// training frames against the modes.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/core/atomic_file.h"
#include "model/pca/local_controls.h"
#include "model/pca/model_io.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli controls MODEL_DIR [--png FILE [--tile PX] [--no-detail]] [--gamma G]\n"
    "                               [--area-fraction F]\n\n"
    "Computes the model's local controls: its K modes rotated (varimax of their surface\n"
    "displacement: coarse shape plus height, area-weighted) so that each control moves one\n"
    "region of the face. Prints, per control, the region it is named after and the share\n"
    "of its energy there, its locality (the fraction of its displacement energy inside the\n"
    "25 % of the face's area where it is densest; a field spread evenly scores 25 %), its\n"
    "share of the modes' displacement variance and its RMS displacement at one standard\n"
    "deviation; then the modes' mean locality for comparison and the training frames'\n"
    "reconstruction residual with K modes and with K controls (the same span: equal up to\n"
    "rounding). Controls are computed when asked (deterministic); nothing is written to the\n"
    "model folder.\n\n"
    "  --png FILE           also write a picture: each control's displacement magnitude over\n"
    "                       the mean texture\n"
    "  --tile PX            the picture's tile size (default 256)\n"
    "  --no-detail          leave the detail controls out of the picture\n"
    "  --gamma G            orthomax family: 1 varimax (default), 0 quartimax\n"
    "  --area-fraction F    the share of the face's area locality is measured in (default 0.25)\n";

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {"--png", "--tile", "--gamma", "--area-fraction"}, {"--no-detail"});
  if (a.positional().size() > 1) throw UsageError("controls takes one MODEL_DIR");
  const std::string dir = a.positional_at(0, "MODEL_DIR");
  pca::LocalControlOptions o;
  o.gamma = a.get_double("--gamma", o.gamma);
  o.area_fraction = a.get_double("--area-fraction", o.area_fraction);
  if (!(o.gamma >= 0 && o.gamma <= 1)) throw UsageError("--gamma must be between 0 and 1");
  if (!(o.area_fraction > 0 && o.area_fraction < 1))
    throw UsageError("--area-fraction must be between 0 and 1");

  const pca::AppearanceModel model = pca::load_model(dir);
  const pca::LocalControls c = pca::compute_local_controls(model, o);
  std::string png;
  if (auto p = a.get("--png")) {
    png = *p;
    const int tile = a.get_int("--tile", 256);
    if (tile < 32 || tile > 2048) throw UsageError("--tile must be between 32 and 2048");
    int count = 0;
    for (const pca::LocalControl& lc : c.controls) count += !lc.detail;
    write_image_atomic(
        png, pca::local_controls_picture(model, c, tile, 6, a.has("--no-detail") ? count : -1));
  }
  const double rel =
      c.residual_modes > 0 ? (c.residual_controls - c.residual_modes) / c.residual_modes : 0.0;

  if (g.json) {
    nlohmann::json list = nlohmann::json::array();
    for (int i = 0; i < c.num_controls(); ++i) {
      const pca::LocalControl& lc = c.controls[static_cast<std::size_t>(i)];
      std::vector<double> column(c.rotation.col(i).data(),
                                 c.rotation.col(i).data() + c.rotation.rows());
      list.push_back({{"index", i},
                      {"name", lc.name},
                      {"region", pca::region_name(lc.region)},
                      {"both_sides", lc.both_sides},
                      {"detail", lc.detail},
                      {"region_share", lc.region_share},
                      {"locality", lc.locality},
                      {"energy_share", lc.energy_share},
                      {"rms_mm", lc.rms_mm},
                      {"centre_img", {lc.centre_img.x(), lc.centre_img.y()}},
                      {"mode_sd_per_control_sd", column}});
    }
    nlohmann::json j = {{"model", dir},
                        {"modes", model.num_modes()},
                        {"frames", model.num_frames()},
                        {"area_fraction", o.area_fraction},
                        {"gamma", o.gamma},
                        {"samples", c.samples},
                        {"face_area_mm2", c.face_area_mm2},
                        {"iterations", c.iterations},
                        {"converged", c.converged},
                        {"named_from_landmarks", c.named_from_landmarks},
                        {"seconds", c.seconds},
                        {"mean_locality_modes", c.mean_locality_modes},
                        {"mean_locality_controls", c.mean_locality_controls},
                        {"mode_locality", c.mode_locality},
                        {"local_threshold", o.local_threshold},
                        {"num_local", c.num_local},
                        {"energy_local", c.energy_local},
                        {"energy_local_modes", c.energy_local_modes},
                        {"residual_modes", c.residual_modes},
                        {"residual_controls", c.residual_controls},
                        {"residual_relative_change", rel},
                        {"controls", list}};
    if (!png.empty()) j["png"] = png;
    print_json(j.dump(2));
    return kOk;
  }
  if (g.quiet) return kOk;
  std::printf("model         %s (%d modes, %d frames)\n", dir.c_str(), model.num_modes(),
              model.num_frames());
  std::printf(
      "rotation      varimax-family (gamma %g) of the modes' surface displacement, %d samples "
      "over\n"
      "              %.0f mm^2 of face; %d iterations%s, %.2f s\n",
      o.gamma, c.samples, c.face_area_mm2, c.iterations, c.converged ? "" : " (not converged)",
      c.seconds);
  std::printf("regions       %s\n", c.named_from_landmarks
                                        ? "from the landmark names"
                                        : "from the face's bounding box (no landmark names)");
  std::printf("locality      energy inside the densest %.0f %% of the face's area\n\n",
              100 * o.area_fraction);
  std::printf("%3s  %-16s %8s %9s %8s %9s\n", "#", "control", "region", "locality", "energy",
              "RMS (mm)");
  for (int i = 0; i < c.num_controls(); ++i) {
    const pca::LocalControl& lc = c.controls[static_cast<std::size_t>(i)];
    std::printf("%3d  %-16s %7.0f%% %8.1f%% %7.1f%% %9.3f\n", i, lc.name.c_str(),
                100 * lc.region_share, 100 * lc.locality, 100 * lc.energy_share, lc.rms_mm);
  }
  int local_modes = 0;
  for (double l : c.mode_locality) local_modes += l >= o.local_threshold;
  std::printf("\nmean locality (energy-weighted): modes %.1f %%, controls %.1f %%\n",
              100 * c.mean_locality_modes, 100 * c.mean_locality_controls);
  std::printf(
      "locality >= %.0f %%: %d of %d controls holding %.1f %% of the displacement variance; %d "
      "modes "
      "holding %.1f %%\n",
      100 * o.local_threshold, c.num_local, c.num_controls(), 100 * c.energy_local, local_modes,
      100 * c.energy_local_modes);
  std::printf(
      "training frames' residual |W(f - f(b))|^2, mean: %d modes %.6g, %d controls %.6g (%+.2g "
      "%%)\n",
      model.num_modes(), c.residual_modes, c.num_controls(), c.residual_controls, 100 * rel);
  if (!png.empty()) std::printf("picture       %s\n", png.c_str());
  return kOk;
}

const Command kCommand{"controls", "local controls of a model: each moves one region of the face",
                       kHelp, &run, 45};

}  // namespace
}  // namespace hf::cli
