// The GUI's scripted actions and its report (the UI tests' and benchmarks'
// handles): --drag-landmark goes through the landmark editor's own drop, and
// --stats writes what the frame showed.
#include <algorithm>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "app/session/session.h"
#include "engine/gl/context.h"
#include "engine/gl/gl.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace hf::gui {

ViewSettings parse_view_settings(const std::string& text) {
  ViewSettings v;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    start = end + 1;
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq),
                      val = eq == std::string::npos ? "" : item.substr(eq + 1);
    auto pick = [&](std::initializer_list<const char*> names) {
      int i = 0;
      for (const char* n : names) {
        if (val == n) return i;
        ++i;
      }
      throw Error("--view " + item + ": unknown value '" + val + "'");
    };
    if (key == "shading") {
      v.shading = pick({"textured", "clay", "height", "normals"});
    } else if (key == "light" && val == "off") {
      v.light_off = true;
    } else if (key == "wireframe" && val.empty()) {
      v.wireframe = true;
    } else if (key == "coarse" && val.empty()) {
      v.coarse = true;
    } else if (key == "image") {
      v.image = pick({"texture", "height", "mask"});
    } else if (key == "landmarks" && val.empty()) {
      v.landmarks = true;
    } else if (key == "coverage" && val.empty()) {
      v.landmarks = v.coverage = true;
    } else if (key == "timeline" && val.empty()) {
      v.timeline = true;
    } else if (key == "controls" && val.empty()) {
      v.controls = true;
    } else if (key == "panels" && val == "off") {
      v.panels = false;
    } else if (key == "mask-disc") {
      std::array<float, 3> d{};
      char* e = nullptr;
      const char* c = val.c_str();
      for (int k = 0; k < 3; ++k) {
        d[k] = std::strtof(c, &e);
        if (e == c || (k < 2 && *e != ':') || (k == 2 && *e))
          throw Error("--view " + item + ": takes mask-disc=X:Y:R");
        c = e + 1;
      }
      if (d[2] <= 0) throw Error("--view " + item + ": the radius must be positive");
      v.mask_discs.push_back(d);
    } else {
      throw Error("--view: unknown item '" + item +
                  "' (shading=..., light=off, wireframe, coarse, image=..., landmarks, coverage, "
                  "timeline, controls, panels=off, mask-disc=X:Y:R)");
    }
  }
  return v;
}

namespace {

void animate(Session& app) {
  if (!app.renderer || app.job || app.settling()) return;
  const int step = app.timing.animation_step++;
  const int k = app.hooks.sweep_mode;
  if (k >= 0 && k < app.num_modes()) {
    // A triangle wave over -2..+2 sd in 0.1 sd steps, starting at 0.
    const int phase = (step + 20) % 80;
    const float sd = (phase < 40 ? phase - 20 : 60 - phase) * 0.1f;
    std::vector<float> p = app.params;
    p[k] = sd * app.loaded->face.sd[k];
    app.frame = -1;
    app.playback.playing = false;
    app.set_params(p);
  }
  if (app.hooks.orbit) app.camera.orbit(4.0f, 0.0f);  // a mouse drag of 4 px a frame
}

void apply_view(Session& app, const ViewSettings& v) {
  if (v.shading >= 0) app.draw.shading = static_cast<engine::Shading>(v.shading);
  if (v.light_off) app.draw.lighting = false;
  app.draw.wireframe |= v.wireframe;
  app.draw.coarse_overlay |= v.coarse;
  if (v.image >= 0) app.image_panel = static_cast<ImagePanel>(v.image);
  if (!v.mask_discs.empty()) {
    app.image_panel = ImagePanel::Mask;
    const int R = app.renderer->image_size();
    cv::Mat edit = app.loaded->face.mask.empty() ? cv::Mat::zeros(R, R, CV_8UC1)
                                                 : app.loaded->face.mask.clone();
    for (const auto& d : v.mask_discs)
      cv::circle(edit, cv::Point(static_cast<int>(d[0]), static_cast<int>(d[1])),
                 static_cast<int>(d[2]), cv::Scalar(255), cv::FILLED);
    apply_mask(app, edit);
    app.mask.edit = edit;
    app.mask.dirty = true;  // previewed, not saved
  }
  if (v.landmarks) {
    if (!app.landmarks.editor) open_landmark_editor(app);
    app.landmarks.expand = true;
    app.landmarks.show_coverage |= v.coverage;
  }
  if (v.timeline) app.timeline.expand = true;
  if (v.controls) app.controls.select_tab = true;
}

}  // namespace

void run_script(Session& app) {
  animate(app);
  if (app.script_done || !app.renderer || app.job) return;
  app.script_done = true;
  try {
    apply_view(app, app.options.view);
  } catch (const std::exception& e) {
    app.report(e.what());
  }
  for (const LandmarkDrag& d : app.hooks.drags) {
    try {
      if (!app.landmarks.editor) open_landmark_editor(app);
      const int i = app.landmarks.editor->tracks().find(d.name);
      if (i < 0) throw Error("--drag-landmark: no landmark called '" + d.name + "' in the tracks");
      app.landmarks.frame = d.frame;
      app.landmarks.selected = i;
      if (!landmark_drop(app, i, Eigen::Vector2f(d.x, d.y)))
        throw Error("--drag-landmark " + d.name + ": the landmark is already there");
      std::printf("dragged %s on frame %d to (%.2f, %.2f)\n", d.name.c_str(), d.frame, d.x, d.y);
    } catch (const std::exception& e) {
      app.report(e.what());
    }
  }
  if (!app.options.export_path.empty()) {
    try {
      exports::ModelExportOptions s =
          exports::parse_export_options(app.options.export_options, app.exporting.settings);
      s.out = app.options.export_path;
      app.exporting.settings = s;
      app.exporting.dialog = true;  // shows the dialog with its progress, as from the menu
      app.start_export(s);
    } catch (const std::exception& e) {
      app.report(e.what());
    }
  }
}

void write_stats(const Session& app, const std::filesystem::path& path, int width, int height) {
  nlohmann::json j;
  j["width"] = width;
  j["height"] = height;
  j["headless"] = app.options.headless;
  j["renderer"] = engine::current_context_info().renderer;
  j["model_loaded"] = app.renderer != nullptr;
  {
    GLint samples = 0;
    glBindFramebuffer(GL_FRAMEBUFFER, app.target_framebuffer);
    glGetIntegerv(GL_SAMPLES, &samples);
    j["samples"] = samples;  // what the window (or target) really has
  }
  if (app.renderer) {
    j["triangles"] = app.renderer->num_grid_triangles();
    j["lod"] = app.renderer->grid_level();
    j["modes"] = app.renderer->num_modes();
    j["frame"] = app.frame;
    std::vector<float> sd;
    for (size_t k = 0; k < app.params.size(); ++k)
      sd.push_back(app.loaded->face.sd[k] > 0 ? app.params[k] / app.loaded->face.sd[k] : 0.0f);
    j["params_sd"] = sd;
    const anim::Animation& a = app.timeline.editor.animation();
    int keys = 0;
    for (const anim::Curve& c : a.curves) keys += static_cast<int>(c.keys.size());
    j["timeline"] = {{"time", app.timeline.transport.time}, {"duration", a.duration()},
                     {"curves", a.curves.size()},           {"keys", keys},
                     {"presets", a.presets.size()},         {"pose", app.timeline.pose}};
    j["controls"] = app.controls.values;  // the control layer (sd), empty until computed
    if (const pca::LocalControls* lc = app.local_controls()) {
      std::vector<std::string> names;
      for (const pca::LocalControl& c : lc->controls) names.push_back(c.name);
      j["control_names"] = names;
    }
    j["model_dir"] = app.loaded->model_dir.string();
  }
  j["split"] = app.scan.on;
  {
    // How the 3D view was seen, so that another renderer can draw the same
    // picture (tools/render-threejs/compare.sh): the face's half of the view
    // (GL pixels, origin bottom left), and its matrices, column-major: the
    // camera's view and projection (millimetres) and the pose the face was
    // drawn at (model millimetres to the view's world).
    const int w = app.scan.on ? app.viewport[2] / 2 : app.viewport[2];
    auto flat = [](const glm::mat4& m) {
      std::vector<float> v;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) v.push_back(m[c][r]);
      return v;
    };
    const float aspect = static_cast<float>(w) / static_cast<float>(std::max(app.viewport[3], 1));
    j["camera"] = {{"viewport", {app.viewport[0], app.viewport[1], w, app.viewport[3]}},
                   {"view", flat(app.camera.view())},
                   {"projection", flat(app.camera.proj(aspect))},
                   {"pose", flat(app.pose_matrix())},
                   {"fov_y_deg", glm::degrees(app.camera.fov_y)}};
  }
  j["view"] = {{"shading", static_cast<int>(app.draw.shading)},
               {"lighting", app.draw.lighting},
               {"wireframe", app.draw.wireframe},
               {"coarse", app.draw.coarse_overlay},
               {"image", static_cast<int>(app.image_panel)},
               {"height_range_mm", app.draw.height_range_mm},
               {"landmark_editor", app.landmarks.editor != nullptr},
               {"mask_texels", app.mask.edit.empty() ? -1 : cv::countNonZero(app.mask.edit)}};
  if (app.scan.on) {
    nlohmann::json sv;
    sv["training_frame"] = app.scan.shown;
    sv["scan_frame"] =
        app.scan.shown >= 0 && app.loaded ? app.loaded->model->frames[app.scan.shown].frame : -1;
    sv["triangles"] = app.scan.view ? app.scan.view->num_triangles() : 0;
    sv["status"] = app.scan.status;
    j["scan_view"] = sv;
  }
  if (!app.round_trip.source.empty()) {
    const auto& rt = app.round_trip;
    j["round_trip"] = {{"tracks", rt.errors.size()},
                       {"rejected", rt.rejected},
                       {"threshold_px", rt.threshold},
                       {"range_px", round_trip_range(rt.errors, rt.threshold)},
                       {"bins", round_trip_histogram(rt.errors, rt.threshold, kRoundTripBins)}};
  }
  j["first_frame_s"] = app.timing.first_frame_s;
  j["process_age_s"] = app.timing.process_age_s;  // add to the *_s times for time since exec
  j["load_s"] = app.timing.load_s;
  j["all_modes_s"] = app.timing.all_modes_s;
  {
    nlohmann::json ph = nlohmann::json::array();
    for (const auto& [what, t] : app.timing.startup) ph.push_back({{"what", what}, {"s", t}});
    j["startup"] = ph;
  }
  std::vector<float> ms = app.timing.frame_ms;
  j["frame_ms"] = ms;
  if (!ms.empty()) {
    std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
    j["frame_ms_median"] = ms[ms.size() / 2];
  }
  j["loop_ms"] = app.timing.loop_ms;
  j["view_drawn"] = app.view_cache.drawn;  // frames whose 3D view was drawn
  j["view_reused"] =
      app.view_cache
          .reused;  // frames that copied the unchanged view  // whole frames, in order (batch runs)
  j["landmark_edits"] = app.landmarks.edits;
  if (!app.exporting.report.is_null()) j["export"] = app.exporting.report;
  j["errors"] = app.errors;
  write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace hf::gui
