// The local controls' wiring (the sliders are panel_modes.cpp's Controls
// tab; the rule between control and mode sliders is ControlsState's, app.h):
// the background computation once per model, the control layer.
#include <Eigen/Core>
#include <cstdio>

#include "app/session/session.h"
#include "model/core/error.h"

namespace hf::gui {

namespace {

Eigen::VectorXf to_eigen(const std::vector<float>& v) {
  return Eigen::Map<const Eigen::VectorXf>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

void Session::tick_controls() {
  ControlsState& c = controls;
  std::erase_if(c.retired, [](const std::unique_ptr<ControlsJob>& j) { return j->done(); });
  if (!loaded || !loaded->complete) return;
  const bool batch = options.batch();
  // A windowed run computes them at once (they are ready when the tab is
  // opened); a batch run only for what its script or keys need.
  if (!batch || !options.controls.empty() || options.view.controls ||
      anim::has_controls(timeline.editor.animation()))
    c.wanted = true;
  if (c.wanted && !c.controls && !c.job && c.status.empty()) {
    c.job = std::make_unique<ControlsJob>("computing the local controls");
    c.status = c.job->title();
    std::shared_ptr<const pca::AppearanceModel> model = loaded->model;
    c.job->start(
        [model](const Progress&, ControlsJob&) { return pca::compute_local_controls(*model); });
  }
  if (!c.job || !c.job->done()) return;
  std::string error;
  std::optional<pca::LocalControls> r = c.job->take(&error);
  c.job.reset();
  if (!r) {
    c.status = "the local controls failed: " + error;
    report(c.status);
    return;
  }
  char s[160];
  std::snprintf(s, sizeof s, "%d controls, %d local (computed in %.2f s)", r->num_controls(),
                r->num_local, r->seconds);
  c.status = s;
  c.values.assign(static_cast<size_t>(r->num_controls()), 0.0f);
  c.controls = std::make_shared<const pca::LocalControls>(std::move(*r));
  if (!c.recovered.empty()) {  // the recovered session's layer (the face is already back)
    if (c.recovered.size() == c.values.size()) c.values = c.recovered;
    c.recovered.clear();
  }
  if (!c.script_done) {  // --control I=V, as its slider
    c.script_done = true;
    for (const auto& [i, v] : options.controls)
      if (i >= 0 && i < c.controls->num_controls())
        set_control(i, v);
      else
        report("--control " + std::to_string(i) + ": the model has " +
               std::to_string(c.controls->num_controls()) + " controls (0 to " +
               std::to_string(c.controls->num_controls() - 1) + ")");
  }
  // Keys opened before the controls were in: checked now, and shown with them.
  const anim::Animation& a = timeline.editor.animation();
  if (anim::has_controls(a)) {
    try {
      anim::check_controls(
          a, *c.controls,
          timeline.file.empty() ? std::filesystem::path("the keys") : timeline.file);
    } catch (const std::exception& e) {
      report(std::string("the keys do not fit this model's controls: ") + e.what());
    }
    timeline.apply = true;
  }
}

std::vector<float> Session::own_modes_sd() const {
  std::vector<float> v = params_sd();
  if (!controls.controls) return v;
  const Eigen::VectorXf add =
      pca::mode_sd_from_controls(*controls.controls, to_eigen(controls.values));
  for (size_t k = 0; k < v.size() && k < static_cast<size_t>(add.size()); ++k) v[k] -= add[k];
  return v;
}

void Session::set_controls(const std::vector<float>& v) {
  if (!controls.controls || v.size() != controls.values.size()) return;
  std::vector<float> face = params_sd();
  const Eigen::VectorXf d =
      pca::mode_sd_from_controls(*controls.controls, to_eigen(v) - to_eigen(controls.values));
  for (size_t k = 0; k < face.size() && k < static_cast<size_t>(d.size()); ++k) face[k] += d[k];
  controls.values = v;
  frame = -1;
  playback.playing = false;
  set_params_sd(face);
}

void Session::set_control(int i, float v) {
  if (i < 0 || i >= static_cast<int>(controls.values.size())) return;
  std::vector<float> c = controls.values;
  c[i] = v;
  set_controls(c);
}

void Session::fold_controls() { std::fill(controls.values.begin(), controls.values.end(), 0.0f); }

void Session::controls_from_face() {
  if (!controls.controls) return;
  const Eigen::VectorXf c = pca::controls_from_mode_sd(*controls.controls, to_eigen(params_sd()));
  controls.values.assign(c.data(), c.data() + c.size());
}

anim::Animation Session::keys_to_write() const {
  anim::Animation a = timeline.editor.animation();
  if (controls.controls) anim::name_controls(a, *controls.controls);
  return a;
}

}  // namespace hf::gui
