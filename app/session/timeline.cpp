// The timeline's wiring (the panel is panel_timeline.cpp; the state without
// drawing is model/anim): the sliders from the curves at the playhead, keys
// from the sliders, recording, the keys file and its autosave.
#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "app/session/session.h"
#include "model/core/error.h"

namespace hf::gui {

namespace fs = std::filesystem;

namespace {

anim::Target mode_target(int k) { return {anim::Target::Kind::Mode, k}; }
anim::Target pose_target(int c) { return {anim::Target::Kind::Pose, c}; }
anim::Target control_target(int i) { return {anim::Target::Kind::Control, i}; }

}  // namespace

fs::path keys_autosave_path(const fs::path& model_dir) {
  return model_dir.parent_path() / (model_dir.filename().string() + ".keys.json");
}

std::vector<float> Session::params_sd() const {
  std::vector<float> v(params.size(), 0.0f);
  for (size_t k = 0; k < v.size(); ++k) {
    const float s = loaded->face.sd[k];
    v[k] = s > 0 ? params[k] / s : 0.0f;
  }
  return v;
}

void Session::set_params_sd(const std::vector<float>& v) {
  std::vector<float> p(params.size(), 0.0f);
  for (size_t k = 0; k < p.size() && k < v.size(); ++k) p[k] = v[k] * loaded->face.sd[k];
  set_params(p);
}

void Session::apply_timeline() {
  if (!loaded) return;
  Timeline& tl = timeline;
  // The modes' own curves and the control curves, added as the file says
  // (ControlsState): targets the recorder takes from the user keep theirs.
  const anim::Sample s = anim::evaluate(tl.editor.animation(), tl.transport.time, num_modes());
  std::vector<float> own = own_modes_sd();
  for (int k = 0; k < num_modes(); ++k)
    if (!tl.recorder.touched(mode_target(k))) own[k] = s.modes[k];
  for (int c = 0; c < anim::kPoseChannels; ++c)
    if (!tl.recorder.touched(pose_target(c))) tl.pose[c] = s.pose[c];
  std::vector<float> values = controls.values;
  for (int i = 0; i < static_cast<int>(values.size()); ++i)
    if (!tl.recorder.touched(control_target(i)))
      values[i] = i < s.controls.size() ? s.controls[i] : 0.0f;
  if (const pca::LocalControls* lc = local_controls()) {
    controls.values = values;
    const Eigen::VectorXf add = pca::mode_sd_from_controls(
        *lc, Eigen::Map<const Eigen::VectorXf>(values.data(), lc->num_controls()));
    for (int k = 0; k < num_modes() && k < add.size(); ++k) own[k] += add[k];
  }
  frame = -1;
  playback.playing = false;
  set_params_sd(own);
}

void Session::tick_timeline(double dt) {
  Timeline& tl = timeline;
  const double duration = tl.editor.animation().duration();
  if (tl.transport.playing) {
    // Recording goes on past the last key (a take may lengthen the animation).
    const double end =
        tl.recorder.recording() ? std::max(duration, tl.transport.time + 1.0) : duration;
    tl.transport.advance(dt, end);
    tl.apply = true;
  }
  if (tl.recorder.recording()) {
    const std::vector<float> v = own_modes_sd();
    for (int k = 0; k < num_modes(); ++k)
      if (tl.recorder.touched(mode_target(k)))
        tl.recorder.sample(mode_target(k), tl.transport.time, v[k]);
    for (int i = 0; i < static_cast<int>(controls.values.size()); ++i)
      if (tl.recorder.touched(control_target(i)))
        tl.recorder.sample(control_target(i), tl.transport.time, controls.values[i]);
    for (int c = 0; c < anim::kPoseChannels; ++c)
      if (tl.recorder.touched(pose_target(c)))
        tl.recorder.sample(pose_target(c), tl.transport.time, tl.pose[c]);
    if (!tl.transport.playing) {  // stopped (or the end without playback.loop): the take ends
      const int n = tl.recorder.stop(tl.editor);
      tl.status = "recorded " + std::to_string(n) + " keys";
    }
  }
  if (tl.apply) {
    tl.apply = false;
    apply_timeline();
  }
  autosave_keys();
}

void Session::key_sliders(const anim::Target* only) {
  if (!loaded) return;
  // Each mode's own part and each control's value (ControlsState): the keys
  // evaluate back to the face.
  const std::vector<float> v = own_modes_sd();
  std::vector<std::pair<anim::Target, double>> keys;
  const anim::Animation& a = timeline.editor.animation();
  for (int k = 0; k < num_modes(); ++k)
    if (only ? *only == mode_target(k) : (std::abs(v[k]) > 1e-6f || a.find(mode_target(k))))
      keys.emplace_back(mode_target(k), v[k]);
  const std::vector<float>& cv = controls.values;
  for (int i = 0; i < static_cast<int>(cv.size()); ++i)
    if (only ? *only == control_target(i) : (cv[i] != 0.0f || a.find(control_target(i))))
      keys.emplace_back(control_target(i), cv[i]);
  for (int c = 0; c < anim::kPoseChannels; ++c)
    if (only ? *only == pose_target(c) : (timeline.pose[c] != 0.0f || a.find(pose_target(c))))
      keys.emplace_back(pose_target(c), timeline.pose[c]);
  timeline.editor.set_keys(keys, timeline.transport.time);
  timeline.status = "keyed " + std::to_string(keys.size()) + " curves at " +
                    std::to_string(timeline.transport.time).substr(0, 5) + " s";
}

void Session::load_keys(const fs::path& path) {
  anim::Animation a = anim::read_keys(path);
  // Control curves are checked against this model's controls (when they are
  // not in yet, when they come: tick_controls).
  if (local_controls()) anim::check_controls(a, *local_controls(), path);
  if (const int m = anim::modes_used(a); m > num_modes())
    timeline.status = "the file keys " + std::to_string(m) + " modes, the model has " +
                      std::to_string(num_modes()) + ": the rest are not shown";
  else
    timeline.status = "read " + path.string();
  timeline.editor.replace(std::move(a));
  timeline.file = path;
  timeline.apply = true;
}

void Session::save_keys(const fs::path& path) {
  anim::write_keys(path, keys_to_write());
  timeline.file = path;
  timeline.status = "saved " + path.string();
}

void Session::open_timeline() {
  Timeline& tl = timeline;
  tl.editor = anim::KeyEditor();
  tl.transport = {};
  tl.pose = {};
  tl.selected_t = -1;
  try {
    if (!options.keys.empty()) {
      load_keys(options.keys);
      tl.apply = options.time >= 0 || options.play;
      tl.transport.time = std::max(0.0, options.time);
      tl.transport.playing = options.play;
    } else if (const fs::path f = keys_autosave_path(loaded->model_dir); fs::exists(f)) {
      // The authored animation of the last session: back under edit, the
      // face left as it is until the playhead moves.
      tl.editor = anim::KeyEditor(anim::read_keys(f));
      tl.status = "the animation autosaved in " + f.string();
    }
  } catch (const std::exception& e) {
    report(std::string("cannot read the keys: ") + e.what());
  }
  tl.autosaved_version = tl.editor.version();
}

void Session::autosave_keys() {
  if (!loaded || !autosaves(*this) || timeline.editor.version() == timeline.autosaved_version)
    return;
  try {
    anim::write_keys(keys_autosave_path(loaded->model_dir), keys_to_write());
  } catch (const std::exception& e) {
    report(std::string("autosave of the keys failed: ") + e.what());
  }
  timeline.autosaved_version = timeline.editor.version();
}

}  // namespace hf::gui
