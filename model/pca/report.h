#pragma once
// Human-readable reports of a model and its evaluation: the text table and
// JSON of `heightface-cli eval` / `info`, and the curves as PNG plots.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/pca/appearance_model.h"
#include "model/pca/evaluate.h"
#include "model/pca/surface_eval.h"

namespace hf::pca {

// A short summary of the model (sizes, modes, weights, variance kept).
std::string model_summary(const AppearanceModel& model);
nlohmann::json model_summary_json(const AppearanceModel& model);

// The evaluation table: one row per number of modes.
std::string evaluation_table(const Evaluation& ev);
nlohmann::json evaluation_json(const Evaluation& ev);

// Writes compactness.png, generalisation.png, specificity.png and
// reconstruction.png into `dir` (atomically); returns their paths.
std::vector<std::filesystem::path> write_evaluation_plots(const Evaluation& ev,
                                                          const std::filesystem::path& dir);

// Surface errors against clean surfaces: table, JSON, and surface_error.png in `dir`.
std::string surface_error_table(const std::vector<SurfaceError>& errors);
nlohmann::json surface_errors_json(const std::vector<SurfaceError>& errors);
std::filesystem::path write_surface_plot(const std::vector<SurfaceError>& errors,
                                         const std::filesystem::path& dir);

}  // namespace hf::pca
