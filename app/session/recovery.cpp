// Crash recovery (issue 6 item 6: "a crash loses nothing"). Landmark edits
// are saved at once into the tracks file; the rest of the session (the
// parameters, the shown frame, the LOD, the view, the mask under edit) is
// autosaved atomically to MODEL_DIR.recovery.json after changes, and a
// clean exit removes it. A recovery file found at start that is newer than
// the model (a rebuild makes it stale) means the last session did not end
// cleanly: the modal offers to recover it.
#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "app/session/session.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/pipeline/project_paths.h"

namespace hf::gui {

namespace fs = std::filesystem;

bool autosaves(const Session& app) {
  if (app.autosave_failed) return false;
  return !app.options.batch() || app.hooks.autosave_batch;
}

nlohmann::json Session::session_state() const {
  nlohmann::json j;
  j["version"] = 1;
  j["model_dir"] = loaded->model_dir.string();
  j["params"] = params;
  j["frame"] = frame;
  j["lod"] = lod;
  j["auto_lod"] = auto_lod;
  j["split"] = scan.on;
  j["camera"] = {{"target", {camera.target.x, camera.target.y, camera.target.z}},
                 {"distance", camera.distance},
                 {"yaw", camera.yaw},
                 {"pitch", camera.pitch}};
  j["shading"] = static_cast<int>(draw.shading);
  // The control layer (ControlsState; empty until computed), the head pose
  // sliders and the playhead.
  j["controls"] = controls.values;
  j["pose"] = timeline.pose;
  j["time"] = timeline.transport.time;
  j["mask_edited"] = mask.dirty;
  j["mask_version"] = mask.version;
  return j;
}

void Session::autosave(bool force) {
  if (!loaded || !renderer || recovery.offered || !autosaves(*this)) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_autosave < std::chrono::seconds(1)) return;
  last_autosave = now;
  nlohmann::json state = session_state();
  if (state == autosaved) return;
  try {
    if (mask.dirty && !mask.edit.empty())
      write_image_atomic(pipeline::recovery_mask_file(loaded->model_dir), mask.edit);
    write_file_atomic(pipeline::recovery_file(loaded->model_dir), state.dump(1) + "\n");
    autosaved = std::move(state);
  } catch (const std::exception& e) {
    report(std::string("autosave failed: ") + e.what());
    autosave_failed = true;  // do not repeat the modal every second
  }
}

void Session::check_recovery() {
  if (!loaded) return;
  const fs::path file = pipeline::recovery_file(loaded->model_dir);
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  const auto model_time = fs::last_write_time(loaded->model_dir / "model.json", ec);
  if (!ec && fs::last_write_time(file, ec) < model_time) {
    discard_recovery();  // the model was rebuilt since: stale
    return;
  }
  const bool batch = options.batch();
  if (batch && hooks.recover == TestHooks::Recover::Default) return;  // leave it for a person
  try {
    recovery.state = nlohmann::json::parse(read_file(file));
  } catch (const std::exception& e) {
    report("the recovery file " + file.string() + " is unreadable (" + e.what() + "); removed it");
    discard_recovery();
    return;
  }
  std::string what = "parameters";
  if (recovery.state.value("frame", -1) >= 0)
    what = "training frame " + std::to_string(recovery.state.value("frame", -1));
  what += ", LOD " + std::to_string(recovery.state.value("lod", lod)) + ", the view";
  if (const auto c = recovery.state.find("controls");
      c != recovery.state.end() && c->is_array() && !c->empty())
    what += ", the local controls";
  if (recovery.state.value("mask_edited", false) &&
      fs::exists(pipeline::recovery_mask_file(loaded->model_dir)))
    what += ", an unsaved mask edit";
  const fs::path& tracks = loaded->tracks;
  if (!loaded->scan_dir.empty() && !tracks.empty() && fs::exists(tracks) &&
      fs::last_write_time(tracks, ec) > model_time)
    what += "; and the tracks file holds landmark edits newer than the model (rebuild to use them)";
  recovery.what = what;
  if (hooks.recover == TestHooks::Recover::Yes)
    apply_recovery();
  else if (hooks.recover == TestHooks::Recover::No)
    discard_recovery();
  else
    recovery.offered = true;
}

void Session::apply_recovery() {
  recovery.offered = false;
  const nlohmann::json& j = recovery.state;
  try {
    std::vector<float> p = j.at("params").get<std::vector<float>>();
    p.resize(params.size(), 0.0f);
    set_params(p);
    frame = j.value("frame", -1);
    if (frame >= static_cast<int>(loaded->model->frames.size())) frame = -1;
    lod = std::clamp(j.value("lod", lod), 1, 64);
    auto_lod = j.value("auto_lod", false);
    scan.on = j.value("split", false);
    const auto& c = j.at("camera");
    camera.target = {c.at("target")[0].get<float>(), c.at("target")[1].get<float>(),
                     c.at("target")[2].get<float>()};
    camera.distance = c.at("distance").get<float>();
    camera.yaw = c.at("yaw").get<float>();
    camera.pitch = c.at("pitch").get<float>();
    draw.shading = static_cast<engine::Shading>(std::clamp(j.value("shading", 0), 0, 3));
    if (j.contains("pose")) {
      const std::vector<float> pose = j.at("pose").get<std::vector<float>>();
      for (size_t c = 0; c < pose.size() && c < timeline.pose.size(); ++c)
        if (std::isfinite(pose[c])) timeline.pose[c] = pose[c];
    }
    timeline.transport.time = std::max(0.0, j.value("time", 0.0));
    // The control layer: the face (params) is already back; the layer says how
    // much of it the control sliders hold. Set when the controls are in.
    std::vector<float> layer =
        j.contains("controls") ? j.at("controls").get<std::vector<float>>() : std::vector<float>{};
    if (!layer.empty()) {
      if (controls.controls && layer.size() == controls.values.size()) {
        controls.values = std::move(layer);
      } else {
        controls.recovered = std::move(layer);
        controls.wanted = true;
      }
    }
    apply_lod();
    const fs::path mp = pipeline::recovery_mask_file(loaded->model_dir);
    if (j.value("mask_edited", false) && fs::exists(mp)) {
      cv::Mat m = cv::imread(mp.string(), cv::IMREAD_GRAYSCALE);
      if (m.rows == loaded->model->image_size() && m.cols == m.rows) {
        mask.edit = m;
        mask.dirty = true;
        image_panel = ImagePanel::Mask;
      }
    }
    recovered = true;
    std::printf("recovered the unsaved session (%s)\n", recovery.what.c_str());
  } catch (const std::exception& e) {
    report("cannot recover the session: " + std::string(e.what()));
  }
  // Consumed: the recovered state is autosaved afresh from here on.
  std::error_code ec;
  fs::remove(pipeline::recovery_file(loaded->model_dir), ec);
  autosaved = nullptr;
}

void Session::discard_recovery() {
  recovery.offered = false;
  if (!loaded) return;
  std::error_code ec;
  fs::remove(pipeline::recovery_file(loaded->model_dir), ec);
  fs::remove(pipeline::recovery_mask_file(loaded->model_dir), ec);
}

void Session::clean_exit() {
  if (!loaded || recovery.offered || !autosaves(*this)) return;
  std::error_code ec;
  fs::remove(pipeline::recovery_file(loaded->model_dir), ec);
  fs::remove(pipeline::recovery_mask_file(loaded->model_dir), ec);
}

}  // namespace hf::gui
