#pragma once
// Human-readable reports of a model and its evaluation: the text table and
// JSON of `heightface-cli eval` / `info`, and the curves as PNG plots.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/pca/appearance_model.h"
#include "model/pca/evaluate.h"

namespace hf::pca {

// A short summary of the model (sizes, modes, weights, variance kept).
std::string model_summary(const AppearanceModel& model);
nlohmann::json model_summary_json(const AppearanceModel& model);

// The evaluation table: one row per number of modes.
std::string evaluation_table(const Evaluation& ev);
nlohmann::json evaluation_json(const Evaluation& ev);

// Writes compactness.png, generalisation.png, specificity.png and
// reconstruction.png into `dir` (atomically); returns their paths.
std::vector<std::filesystem::path> write_evaluation_plots(const Evaluation& ev, const std::filesystem::path& dir);

}  // namespace hf::pca
