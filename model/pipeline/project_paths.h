#pragma once
// Where things live: a model folder and what goes with it (its build cache,
// its tracks, the app's autosave), the scan folder it was built from, and the
// built-in demo. The one place that knows these conventions: the CLI, the GUI
// and app/demo.sh (through `heightface-cli demo`) all ask here. The layout is
// drawn in docs/design.md ("Folders"); the record a model folder keeps of its
// sources is model.json's "source" (docs/model-format.md).
#include <filesystem>

#include "model/core/progress.h"
#include "model/synth/synth.h"

namespace hf::pipeline {

// Whether `dir` holds a model (a model.json).
bool is_model_dir(const std::filesystem::path& dir);

// The model folder `heightface-cli build SCAN_DIR` writes without -o: SCAN_DIR.model.
std::filesystem::path default_model_dir(const std::filesystem::path& scan_dir);
// The model folder the app builds for, and opens from, a scan folder:
// SCAN_DIR/.heightface/model.
std::filesystem::path app_model_dir(const std::filesystem::path& scan_dir);
// The build cache of a model folder: MODEL_DIR.cache, beside it.
std::filesystem::path default_cache_dir(const std::filesystem::path& model_dir);
// The tracks file beside a model folder (MODEL_DIR/../tracks.json): where the
// app's builds save their tracks and later builds and the landmark editor read them.
std::filesystem::path tracks_beside(const std::filesystem::path& model_dir);
// The tracks file a build writes into the model folder when it is given no
// tracks file to read or save (MODEL_DIR/tracks.json), so the model knows them.
inline constexpr const char* kTracksInModel = "tracks.json";
// The app's autosave of a session on a model, and its unsaved mask edit:
// MODEL_DIR.recovery.json and MODEL_DIR.recovery_mask.png, beside the folder.
std::filesystem::path recovery_file(const std::filesystem::path& model_dir);
std::filesystem::path recovery_mask_file(const std::filesystem::path& model_dir);

// How a model folder refers to a file outside it: relative to the folder
// where both lie under one root (lexically, on absolute normal paths), else
// absolute; generic form ('/').
std::string path_from_model(const std::filesystem::path& model_dir,
                            const std::filesystem::path& file);

// The scan folder and tracks file of a model folder: model.json's "source"
// where it records them (resolved against the folder; kept only where they
// exist), else what the layout tells (SCAN/.heightface/model, or DIR/model
// beside DIR/scan, as the demo is; tracks: tracks_beside). Each is empty when
// neither finds one. Throws hf::Error when model.json is unreadable.
struct ModelSources {
  std::filesystem::path scan_dir;
  std::filesystem::path tracks;
  bool recorded = false;  // model.json records them (else found from the layout, or not found)
};
ModelSources model_sources(const std::filesystem::path& model_dir);

// The built-in demo: a synthetic capture of the LeePerrySmith head, its model
// and tracks, generated and built once into DIR = $HEIGHTFACE_DEMO_DIR, or
// ~/.cache/heightface/demo: DIR/scan, DIR/model, DIR/tracks.json (=
// tracks_beside(DIR/model)), DIR/model.cache.
struct Demo {
  std::filesystem::path dir, scan, model, tracks;
};
Demo demo_folders();
// The demo's capture (synth::Options): 60 frames, 512^2 textures, seed 1.
synth::Options demo_capture();

// What prepare_demo has to do, and did.
struct DemoWork {
  bool synthesise = false;  // the scan folder is missing
  bool build = false;       // the model is missing, older than the scan, or lacks masked_fill.bin
  bool retrack = false;  // the build tracks (and saves demo.tracks) instead of reading demo.tracks
};
DemoWork demo_work(const Demo& demo);
// Generates the capture and builds the model where demo_work says so (a
// build of a new capture tracks it and saves demo.tracks; other builds read
// demo.tracks, so the landmark editor's corrections stay).
// Progress: synthesis over [0, 0.3], the build over the rest. Returns what it
// did. Throws hf::Error, hf::Cancelled.
DemoWork prepare_demo(const Demo& demo, const Progress& progress = no_progress());

}  // namespace hf::pipeline
