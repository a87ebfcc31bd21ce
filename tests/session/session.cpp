// The GUI's session (app/session/) driven by its own calls, on a headless GL
// context and without ImGui: what a panel does when a person moves a slider,
// keys the timeline, drags a control or a landmark, or answers the recovery
// modal, checked against numbers the test sets.
#include "app/session/session.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/render/offscreen.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/pipeline/project_paths.h"
#include "model/track/tracks.h"
#include "tests/app/pixel_diff.h"
#include "tests/app/small_scan.h"
#include "tests/engine/gl_fixture.h"

namespace fs = std::filesystem;
using hf::gui::Session;

namespace {

constexpr int kW = 480, kH = 360;

// Ticks the session (as the GUI's frame loop does) until its model is shown
// and nothing is left to settle; false after `seconds`.
bool settle(Session& s, double seconds = 120.0) {
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    s.tick(1.0 / 60.0);
    if (s.renderer && !s.job && !s.settling()) return true;
    if (!s.job && !s.errors.empty()) return false;
  }
  return false;
}

// The 3D view drawn into `target` as the GUI's frame draws it; RGBA pixels.
cv::Mat draw(Session& s, hf::engine::OffscreenTarget& target) {
  s.target_framebuffer = target.draw_framebuffer();
  s.viewport[0] = 0;
  s.viewport[1] = 0;
  s.viewport[2] = kW;
  s.viewport[3] = kH;
  hf::gui::viewport_draw(s, kW, kH);
  return target.read_rgba();
}

// Share of pixels whose largest channel differs by more than 8 (the GUI tests' measure).
double changed(const cv::Mat& rgba_a, const cv::Mat& rgba_b) {
  cv::Mat a, b;
  cv::cvtColor(rgba_a, a, cv::COLOR_RGBA2BGR);
  cv::cvtColor(rgba_b, b, cv::COLOR_RGBA2BGR);
  return hf::test::gui::diff(a, b, cv::Rect(0, 0, a.cols, a.rows), 8).fraction;
}

// A batch session (headless: no person to answer, nothing autosaved unless asked).
void batch(Session& s) {
  s.options.headless = true;
  s.options.width = kW;
  s.options.height = kH;
}

}  // namespace

TEST_CASE("the command line keeps the test hooks apart from the user's options", "[session]") {
  std::vector<std::string> args = {
      "heightface", "scan",      "--mode", "1=1.5",           "--lod",
      "12",         "--stats",   "s.json", "--drag-landmark", "nose:3:10,20.5",
      "--orbit",    "--recover", "yes",    "--headless"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  const hf::gui::CommandLine cl =
      hf::gui::parse_options(static_cast<int>(argv.size()), argv.data());
  CHECK(cl.options.input == "scan");
  REQUIRE(cl.options.modes.size() == 1);
  CHECK(cl.options.modes[0] == std::pair<int, float>(1, 1.5f));
  CHECK(cl.options.lod == 12);
  CHECK(cl.options.batch());
  CHECK(cl.hooks.stats == "s.json");
  REQUIRE(cl.hooks.drags.size() == 1);
  CHECK(cl.hooks.drags[0].name == "nose");
  CHECK(cl.hooks.drags[0].frame == 3);
  CHECK(cl.hooks.drags[0].y == 20.5f);
  CHECK(cl.hooks.orbit);
  CHECK(cl.hooks.recover == hf::gui::TestHooks::Recover::Yes);
  CHECK(!cl.help);

  auto error_of = [](std::vector<std::string> a) {
    std::vector<char*> v;
    for (auto& s : a) v.push_back(s.data());
    try {
      hf::gui::parse_options(static_cast<int>(v.size()), v.data());
    } catch (const hf::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(error_of({"heightface", "--lod", "99"}).find("--lod") != std::string::npos);
  CHECK(error_of({"heightface", "--mode", "1"}).find("I=V") != std::string::npos);
  CHECK(error_of({"heightface", "--frobnicate"}).find("--frobnicate") != std::string::npos);
  CHECK(error_of({"heightface", "--headless"}).find("--screenshot") != std::string::npos);
  CHECK(error_of({"heightface", "a", "b"}).find("one folder") != std::string::npos);
}

TEST_CASE("sliders, keys, controls and a landmark drag through the session's calls", "[session]") {
  hf::test::gl();
  hf::test::TempDir work("session_drive");
  const fs::path scan = hf::test::gui::copy_small_scan(work.path());
  hf::engine::OffscreenTarget target(kW, kH, 0);

  Session s;
  batch(s);
  s.open(scan);
  REQUIRE(settle(s));
  INFO((s.errors.empty() ? std::string() : s.errors.front()));
  REQUIRE(s.errors.empty());
  REQUIRE(s.loaded->scan_dir == scan);
  const int K = s.num_modes();
  REQUIRE(K >= 2);

  // A mode slider moves the face; back at zero it is the mean face again.
  const cv::Mat mean = draw(s, target);
  std::vector<float> sd(K, 0.0f);
  sd[0] = 2.0f;
  s.set_params_sd(sd);
  const cv::Mat moved = draw(s, target);
  CHECK(s.params_sd()[0] == Approx(2.0f));
  const double share = changed(mean, moved);
  INFO("pixels changed by mode 0 at 2 sd: " << 100 * share << " %");
  CHECK(share > 0.005);
  s.reset_params();
  CHECK(changed(mean, draw(s, target)) < 0.0005);

  // Keys from the sliders at two times; linear in between, held after the last.
  sd.assign(K, 0.0f);
  sd[1] = 1.0f;
  s.set_params_sd(sd);
  s.timeline.transport.time = 0.0;
  s.key_sliders();
  sd[1] = -1.0f;
  s.set_params_sd(sd);
  s.timeline.transport.time = 1.0;
  s.key_sliders();
  const hf::anim::Target mode1{hf::anim::Target::Kind::Mode, 1};
  s.timeline.editor.set_interpolation(mode1, hf::anim::Interpolation::Linear);
  REQUIRE(s.timeline.editor.animation().duration() == 1.0);
  s.timeline.transport.time = 0.25;
  s.apply_timeline();
  CHECK(s.params_sd()[1] == Approx(0.5f).margin(1e-5));
  CHECK(s.params_sd()[0] == Approx(0.0f).margin(1e-6));
  s.timeline.transport.time = 3.0;
  s.apply_timeline();
  CHECK(s.params_sd()[1] == Approx(-1.0f).margin(1e-5));
  // Undo takes the interpolation back to the default (cubic); a key in the
  // middle then bends the curve, and the cubic stays within its keys' range.
  s.timeline.editor.undo();
  REQUIRE(s.timeline.editor.animation().find(mode1));
  CHECK(s.timeline.editor.animation().find(mode1)->interpolation == hf::anim::Interpolation::Cubic);
  sd[1] = 0.8f;
  s.set_params_sd(sd);
  s.timeline.transport.time = 0.5;
  s.key_sliders();
  for (double t : {0.1, 0.25, 0.4}) {
    s.timeline.transport.time = t;
    s.apply_timeline();
    CHECK(s.params_sd()[1] <= 1.0f + 1e-5f);
    CHECK(s.params_sd()[1] >= 0.8f - 1e-5f);
  }
  s.timeline.transport.time = 0.75;
  s.apply_timeline();
  CHECK(s.params_sd()[1] < 0.8f);
  CHECK(s.params_sd()[1] > -1.0f);

  // A local control: the face moves by the control's column, the modes' own part stays.
  s.reset_params();
  s.controls.wanted = true;
  REQUIRE(settle(s));
  REQUIRE(s.local_controls());
  const hf::pca::LocalControls& lc = *s.local_controls();
  s.set_control(0, 1.5f);
  const std::vector<float> face = s.params_sd();
  for (int k = 0; k < K; ++k) CHECK(face[k] == Approx(1.5f * lc.rotation(k, 0)).margin(1e-5));
  for (float own : s.own_modes_sd()) CHECK(own == Approx(0.0f).margin(1e-5));
  s.controls_from_face();  // the face unchanged, all of it in the control layer
  CHECK(s.params_sd()[0] == Approx(face[0]).margin(1e-5));
  CHECK(s.controls.values[0] == Approx(1.5f).margin(1e-4));

  // A landmark dropped in the editor is locked there and saved to the tracks file.
  s.frame = 2;
  hf::gui::open_landmark_editor(s);
  REQUIRE(s.landmarks.editor);
  CHECK(s.landmarks.frame == 2);
  const Eigen::Vector2f at = s.landmarks.editor->tracks().tracks[0].px[2];
  const Eigen::Vector2f to = at + Eigen::Vector2f(3.0f, -2.0f);
  CHECK(!hf::gui::landmark_drop(s, 0, at + Eigen::Vector2f(0.1f, 0.1f)));  // under 1/4 px
  REQUIRE(hf::gui::landmark_drop(s, 0, to));
  const hf::track::Tracks saved = hf::track::read_tracks(s.loaded->tracks);
  CHECK((saved.tracks[0].px[2] - to).norm() < 1e-3f);
  CHECK(saved.tracks[0].locked(2));
  CHECK_THROWS_WITH(hf::gui::landmark_drop(s, 100000, to), Catch::Contains("no landmark"));

  // The frames to correct: a landmark dropped across the opposite edge of
  // one of its triangles turns that triangle over (a person placed it: the
  // build may not move it), so its frame is marked, until undone.
  hf::gui::LandmarkEditor& e = s.landmarks;
  hf::gui::update_texture_folds(s);
  REQUIRE(e.folds_note.empty());
  REQUIRE(static_cast<int>(e.folds.triangles.size()) == e.editor->tracks().num_frames);
  const bool marked_before = std::binary_search(e.folds.frames.begin(), e.folds.frames.end(), 2);
  const hf::MatX3i& T = s.loaded->model->topology.triangles;
  int tri = 0;
  while (tri < T.rows() &&
         (e.folds.track_of_vertex[T(tri, 0)] < 0 || e.folds.track_of_vertex[T(tri, 1)] < 0 ||
          e.folds.track_of_vertex[T(tri, 2)] < 0))
    ++tri;
  REQUIRE(tri < T.rows());
  const int a = e.folds.track_of_vertex[T(tri, 0)], b = e.folds.track_of_vertex[T(tri, 1)],
            c = e.folds.track_of_vertex[T(tri, 2)];
  const auto& px = e.editor->tracks().tracks;
  const Eigen::Vector2f across = px[b].px[2] + px[c].px[2] - px[a].px[2];
  REQUIRE(hf::gui::landmark_drop(s, a, across));
  hf::gui::update_texture_folds(s);
  REQUIRE(std::binary_search(e.folds.frames.begin(), e.folds.frames.end(), 2));
  const std::vector<int>& here = e.folds.triangles[2];
  CHECK(std::find(here.begin(), here.end(), tri) != here.end());
  REQUIRE(e.editor->undo());
  hf::gui::save_landmarks(s);
  hf::gui::update_texture_folds(s);
  CHECK(std::binary_search(e.folds.frames.begin(), e.folds.frames.end(), 2) == marked_before);
}

TEST_CASE("the autosaved state is recovered by the next session, a clean exit removes it",
          "[session]") {
  hf::test::gl();
  hf::test::TempDir work("session_recover");
  const fs::path scan = hf::test::gui::copy_small_scan(work.path());
  const fs::path model_dir = scan / ".heightface" / "model";
  const fs::path file = hf::pipeline::recovery_file(model_dir);
  {
    Session s;
    batch(s);
    s.hooks.autosave_batch = true;
    s.open(scan);
    REQUIRE(settle(s));
    std::vector<float> sd(s.num_modes(), 0.0f);
    sd[0] = -1.25f;
    s.set_params_sd(sd);
    s.lod = 7;
    s.timeline.pose[0] = 5.0f;  // yaw, degrees
    s.timeline.transport.time = 0.75;
    s.controls.wanted = true;  // and a control dragged on top of the modes
    REQUIRE(settle(s));
    REQUIRE(s.local_controls());
    s.set_control(1, 0.5f);
    s.autosave(true);
    REQUIRE(fs::exists(file));
    const nlohmann::json j = nlohmann::json::parse(hf::read_file(file));
    CHECK(j["lod"] == 7);
    // No clean exit: the session "crashes" here.
  }
  {
    Session s;
    batch(s);
    s.hooks.recover = hf::gui::TestHooks::Recover::Yes;
    s.open(scan);
    REQUIRE(settle(s));
    CHECK(s.recovered);
    REQUIRE(s.local_controls());
    CHECK(s.params_sd()[0] ==
          Approx(-1.25f + 0.5f * s.local_controls()->rotation(0, 1)).margin(1e-5));
    CHECK(s.lod == 7);
    CHECK(s.timeline.pose[0] == 5.0f);
    CHECK(s.timeline.transport.time == 0.75);
    // The control layer comes back once the controls are computed; the face does not move.
    CHECK(s.controls.values[1] == Approx(0.5f));
    CHECK(s.own_modes_sd()[0] == Approx(-1.25f).margin(1e-5));
    CHECK(!fs::exists(file));  // consumed
    s.hooks.autosave_batch = true;
    s.set_params_sd(std::vector<float>(s.num_modes(), 0.5f));
    s.autosave(true);
    REQUIRE(fs::exists(file));
    s.clean_exit();
    CHECK(!fs::exists(file));
  }
}
