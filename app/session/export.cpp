// Export from the app: the dialog's settings run by the CLI's
// exports::export_model on a worker thread (the dialog: app/gui/panel_export.cpp).
#include <cstdio>
#include <filesystem>

#include "app/session/session.h"
#include "model/anim/keys.h"

namespace hf::gui {

void Session::start_export(exports::ModelExportOptions s) {
  if (!loaded) {
    report("export: no model is open");
    return;
  }
  if (!loaded->complete) {
    report("export: the model's modes are still loading; try again in a moment");
    return;
  }
  if (exporting.job) {
    report("export: an export is already running");
    return;
  }
  if (s.animation == exports::AnimationChoice::Authored) {
    const anim::Animation& a = timeline.editor.animation();
    const pca::LocalControls* lc = local_controls();
    if (anim::has_controls(a) && !lc) {
      report("export: the local controls are still being computed; try again in a moment");
      return;
    }
    try {
      if (lc) anim::check_controls(a, *lc, "the timeline");
      s.track = a.curves.empty() ? gltf::ParamTrack{}
                                 : anim::sample_track(a, anim::track_modes(a, lc), lc);
    } catch (const std::exception& e) {
      report(std::string("export: ") + e.what());
      return;
    }
  }
  s.controls = controls.controls;  // a keys file's control curves need no second computation
  exporting.job = std::make_unique<ExportJob>("exporting to " + s.out.string());
  exporting.status = exporting.job->title();
  std::shared_ptr<const pca::AppearanceModel> model = loaded->model;
  exporting.job->start([model, s](const Progress& progress, ExportJob&) {
    return exports::export_model(*model, s, progress);
  });
}

void Session::poll_export() {
  if (!exporting.job || !exporting.job->done()) return;
  std::string error;
  const std::optional<exports::ModelExportReport> r = exporting.job->take(&error);
  exporting.job.reset();
  if (error == "cancelled") {
    exporting.status = "export cancelled";
  } else if (!r) {
    exporting.status = "export failed";
    report("export failed: " + error);
  } else {
    exporting.status = r->summary;
    for (const auto& w : r->warnings) exporting.status += "\nwarning: " + w;
    exporting.report = r->json;
    std::printf("%s\n", exporting.status.c_str());
  }
}

}  // namespace hf::gui
