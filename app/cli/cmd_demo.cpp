// heightface-cli demo: the built-in demo's capture and model, made once (the
// same definition the app opens with no folder: pipeline::demo_folders,
// pipeline::demo_capture), and where they are.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/cli/cli.h"
#include "model/pipeline/project_paths.h"

namespace hf::cli {
namespace {

const char* kHelp =
    "usage: heightface-cli demo [--dir]\n\n"
    "Makes the built-in demo where it is missing: a synthetic 60-frame capture of\n"
    "the LeePerrySmith head (512^2 textures, seed 1) in DIR/scan, its model in\n"
    "DIR/model and tracks in DIR/tracks.json, with DIR = $HEIGHTFACE_DEMO_DIR or\n"
    "~/.cache/heightface/demo. The model is rebuilt when the capture is newer or\n"
    "the model predates masked_fill.bin. The app (`heightface` with no folder)\n"
    "opens the same demo. Prints the folders (--json: as an object).\n\n"
    "  --dir   print DIR only, and make nothing\n";

int run(const std::vector<std::string>& argv, const Globals& g) {
  Args a(argv, {}, {"--dir"});
  if (!a.positional().empty())
    throw UsageError("demo takes no folder (set HEIGHTFACE_DEMO_DIR to move it)");
  const pipeline::Demo d = pipeline::demo_folders();
  if (a.has("--dir")) {
    std::printf("%s\n", d.dir.string().c_str());
    return kOk;
  }
  const pipeline::DemoWork w = pipeline::prepare_demo(d, make_progress(g));
  finish_progress(g);
  if (g.json) {
    print_json(nlohmann::json({{"dir", d.dir.string()},
                               {"scan_dir", d.scan.string()},
                               {"model_dir", d.model.string()},
                               {"tracks", d.tracks.string()},
                               {"synthesised", w.synthesise},
                               {"built", w.build}})
                   .dump(2));
  } else if (!g.quiet) {
    std::printf("demo: scan folder %s%s, model %s%s, tracks %s\n", d.scan.string().c_str(),
                w.synthesise ? " (generated)" : "", d.model.string().c_str(),
                w.build ? " (built)" : "", d.tracks.string().c_str());
  }
  return kOk;
}

const Command kCommand{"demo",
                       "make the built-in demo's capture and model (once) and print where they are",
                       kHelp, &run, 1};

}  // namespace
}  // namespace hf::cli
