// UI tests of the GUI binary (issue 6 item 10): it runs under Xvfb (or
// headless on EGL), shows the small scan's model, and reports through
// --screenshot and --stats.
#include "tests/app/gui_fixture.h"

#ifdef HEIGHTFACE_GUI_PATH
#include <catch2/catch.hpp>

#include "model/pca/local_controls.h"
#include "model/pca/model_io.h"
#include "model/track/tracks.h"

namespace {

using namespace hf::test::gui;

#define REQUIRE_DISPLAY()                                                 \
  if (!have_display()) {                                                  \
    WARN("no DISPLAY and no xvfb-run: the windowed GUI test is skipped"); \
    return;                                                               \
  }

void require_ok(const GuiRun& r) {
  INFO(r.output);
  REQUIRE(r.status == 0);
  REQUIRE(!r.shot.empty());
  REQUIRE(r.shot.cols == kWidth);
  REQUIRE(r.shot.rows == kHeight);
  REQUIRE(r.stats.value("model_loaded", false));
  // Every GL object went while its context was current (engine/gl/context.h).
  CHECK(r.output.find("released with no GL context current") == std::string::npos);
}

}  // namespace

TEST_CASE("gui: moving a mode slider changes the face's pixels", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_mode");
  const GuiRun a = run_gui(scan, "--mode 0=0", work.path(), false, "a");
  const GuiRun a2 = run_gui(scan, "--mode 0=0", work.path(), false, "a2");
  const GuiRun b = run_gui(scan, "--mode 0=2", work.path(), false, "b");
  require_ok(a);
  require_ok(a2);
  require_ok(b);
  CHECK(a.stats["params_sd"][0].get<double>() == Approx(0.0));
  CHECK(b.stats["params_sd"][0].get<double>() == Approx(2.0));
  // The same parameters render the same view (so a difference is the slider's).
  const PixelDiff same = diff(a.shot, a2.shot, view_rect(), 2);
  CHECK(same.fraction < 0.001);
  // Mode 1 at +2 sd moves and recolours a good part of the face.
  const PixelDiff moved = diff(a.shot, b.shot, view_rect(), 8);
  INFO("mode 0 = 2 sd: " << moved.fraction * 100 << "% of the view changed, mean " << moved.mean);
  CHECK(moved.fraction > 0.02);
}

TEST_CASE("gui: the LOD sets the triangle count (coarse triangles x L^2)", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  const auto model = hf::pca::load_model(scan / ".heightface" / "model");
  const long coarse = model.topology.triangles.rows();
  hf::test::TempDir work("gui_lod");
  const GuiRun lo = run_gui(scan, "--lod 3", work.path(), false, "lo");
  const GuiRun hi = run_gui(scan, "--lod 12", work.path(), false, "hi");
  require_ok(lo);
  require_ok(hi);
  CHECK(lo.stats["lod"] == 3);
  CHECK(hi.stats["lod"] == 12);
  CHECK(lo.stats["triangles"].get<long>() == coarse * 9);
  CHECK(hi.stats["triangles"].get<long>() == coarse * 144);
}

TEST_CASE("gui: a dragged landmark is saved to the tracks file, locked", "[gui]") {
  REQUIRE_DISPLAY();
  hf::test::TempDir work("gui_drag");
  const auto scan = copy_small_scan(work.path());
  const auto tracks_file = scan / ".heightface" / "tracks.json";
  const hf::track::Tracks before = hf::track::read_tracks(tracks_file);
  // A kept, unlocked landmark; move it by (+3, -2) px on frame 2.
  int i = -1;
  for (int t = 0; t < static_cast<int>(before.tracks.size()) && i < 0; ++t)
    if (before.tracks[t].status == hf::track::TrackStatus::Kept && !before.tracks[t].locked(2))
      i = t;
  REQUIRE(i >= 0);
  const auto& tr = before.tracks[i];
  const Eigen::Vector2f to = tr.px[2] + Eigen::Vector2f(3.0f, -2.0f);
  char arg[256];
  std::snprintf(arg, sizeof arg, "--drag-landmark %s:2:%.3f,%.3f", tr.name.c_str(), to.x(), to.y());
  const GuiRun r = run_gui(scan, arg, work.path(), false, "drag");
  require_ok(r);
  CHECK(r.stats["landmark_edits"] == 1);
  const hf::track::Tracks after = hf::track::read_tracks(tracks_file);
  REQUIRE(after.tracks.size() == before.tracks.size());
  const auto& ta = after.tracks[after.find(tr.name)];
  CHECK(ta.px[2].x() == Approx(to.x()).margin(1e-3));
  CHECK(ta.px[2].y() == Approx(to.y()).margin(1e-3));
  CHECK(ta.locked(2));
  // Frame 0 is the tracker's anchor: unchanged.
  CHECK((ta.px[0] - tr.px[0]).norm() < 1e-3f);
  // An unknown name is an error the GUI reports (and exits non-zero in batch mode).
  const GuiRun bad =
      run_gui(scan, "--drag-landmark no_such_point:2:1,1", work.path(), false, "bad");
  INFO(bad.output);
  CHECK(bad.status == 1);
  CHECK(bad.output.find("no landmark called 'no_such_point'") != std::string::npos);
}

TEST_CASE("gui: a model folder opened directly finds its scan: the landmark editor saves there",
          "[gui]") {
  REQUIRE_DISPLAY();
  hf::test::TempDir work("gui_model_dir");
  const auto scan = copy_small_scan(work.path());
  const auto tracks_file = scan / ".heightface" / "tracks.json";
  const hf::track::Tracks before = hf::track::read_tracks(tracks_file);
  const auto& tr = before.tracks.back();
  const Eigen::Vector2f to = tr.px[1] + Eigen::Vector2f(-2.0f, 2.0f);
  char arg[256];
  std::snprintf(arg, sizeof arg, "--drag-landmark %s:1:%.3f,%.3f --view landmarks", tr.name.c_str(),
                to.x(), to.y());
  const GuiRun r = run_gui(scan / ".heightface" / "model", arg, work.path(), true, "drag");
  require_ok(r);
  CHECK(r.stats["landmark_edits"] == 1);
  CHECK(r.stats["view"]["landmark_editor"] == true);
  const hf::track::Tracks after = hf::track::read_tracks(tracks_file);
  CHECK((after.tracks[after.find(tr.name)].px[1] - to).norm() < 1e-3f);
}

TEST_CASE("gui: --view sets up each view, and each changes what is shown", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_views");
  const GuiRun plain = run_gui(scan, "", work.path(), true, "plain");
  require_ok(plain);
  // The mean-shape image panel (right column) and the 3D view.
  const cv::Rect image_rect(kWidth - 320, 60, 300, 250);
  struct Case {
    const char* args;
    bool view_changes, image_changes;
  };
  for (const Case& c :
       {Case{"--view shading=clay", true, false}, Case{"--view shading=height", true, false},
        Case{"--view shading=normals", true, false}, Case{"--view wireframe,coarse", true, false},
        Case{"--view image=height", false, true}, Case{"--view image=mask", false, true}}) {
    INFO(c.args);
    const GuiRun r = run_gui(scan, c.args, work.path(), true, "v");
    require_ok(r);
    const PixelDiff v = diff(plain.shot, r.shot, view_rect(), 8),
                    im = diff(plain.shot, r.shot, image_rect, 8);
    INFO("view " << v.fraction * 100 << "% changed, image panel " << im.fraction * 100 << "%");
    CHECK((v.fraction > 0.02) == c.view_changes);
    CHECK((im.fraction > 0.05) == c.image_changes);
  }
  // The mask editor's preview: a painted disc is substituted in the face.
  const GuiRun m = run_gui(scan, "--view mask-disc=32:32:8", work.path(), true, "mask");
  require_ok(m);
  CHECK(m.stats["view"]["image"] == 2);
  const int masked_before =
      cv::countNonZero(hf::pca::load_model(scan / ".heightface" / "model").mask);
  CHECK(m.stats["view"]["mask_texels"].get<int>() > masked_before + 100);
  CHECK(diff(plain.shot, m.shot, view_rect(), 8).fraction > 0.005);
  // A bad item is refused with the list of items.
  const GuiRun bad = run_gui(scan, "--view shading=glass", work.path(), true, "bad");
  CHECK(bad.status == 2);
  CHECK(bad.output.find("unknown value 'glass'") != std::string::npos);
}

TEST_CASE("gui: --view panels=off draws the 3D view alone over the window, and --stats says how",
          "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_panels");
  const GuiRun plain = run_gui(scan, "", work.path(), true, "plain");
  const GuiRun bare = run_gui(scan, "--view panels=off", work.path(), true, "bare");
  require_ok(plain);
  require_ok(bare);
  auto viewport = [](const GuiRun& r) {
    return r.stats["camera"]["viewport"].get<std::vector<int>>();
  };
  CHECK(viewport(plain) == std::vector<int>{360, 0, kWidth - 360 - 330, kHeight});
  CHECK(viewport(bare) == std::vector<int>{0, 0, kWidth, kHeight});
  CHECK(bare.stats["camera"]["view"].size() == 16);
  CHECK(bare.stats["camera"]["projection"].size() == 16);
  CHECK(bare.stats["camera"]["pose"].size() == 16);
  // The left column: panels with them, the view's background colour without.
  const cv::Rect left(10, 30, 300, 200);
  auto background_share = [&](const cv::Mat& shot) {
    int n = 0;
    for (int y = left.y; y < left.br().y; ++y)
      for (int x = left.x; x < left.br().x; ++x) {
        const cv::Vec3b p = shot.at<cv::Vec3b>(y, x);  // BGR; clear colour 0.16, 0.17, 0.19
        n += std::abs(p[2] - 41) <= 2 && std::abs(p[1] - 43) <= 2 && std::abs(p[0] - 48) <= 2;
      }
    return static_cast<double>(n) / left.area();
  };
  CHECK(background_share(bare.shot) > 0.99);
  CHECK(background_share(plain.shot) < 0.5);
}

TEST_CASE("gui: --frame shows a training frame's parameters", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  const auto model = hf::pca::load_model(scan / ".heightface" / "model");
  hf::test::TempDir work("gui_frame");
  const GuiRun f0 = run_gui(scan, "--frame 0", work.path(), false, "f0");
  const GuiRun f4 = run_gui(scan, "--frame 4", work.path(), false, "f4");
  require_ok(f0);
  require_ok(f4);
  CHECK(f4.stats["frame"] == 4);
  for (int k = 0; k < model.num_modes(); ++k) {
    const double sd = std::sqrt(model.eigenvalues[k]);
    CHECK(f4.stats["params_sd"][k].get<double>() ==
          Approx(model.frames[4].params[k] / sd).margin(1e-4));
  }
  CHECK(diff(f0.shot, f4.shot, view_rect(), 8).fraction > 0.005);
}

TEST_CASE("gui: headless EGL renders the same frame as the window", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_headless");
  for (const char* msaa : {"--msaa 0", "--msaa 4"}) {
    const std::string args = std::string(msaa) + " --mode 1=-1.5 --lod 10";
    const GuiRun w = run_gui(scan, args, work.path(), false, "w");
    const GuiRun h = run_gui(scan, args, work.path(), true, "h");
    require_ok(w);
    require_ok(h);
    CHECK(h.stats["headless"] == true);
    CHECK(h.stats["triangles"] == w.stats["triangles"]);
    const PixelDiff d = diff(w.shot, h.shot, view_rect(), 2);
    // The panels too (the model panel's text and the mode sliders).
    const PixelDiff panels = diff(w.shot, h.shot, cv::Rect(0, 0, 360, 300), 2);
    INFO(msaa << ": " << d.fraction * 100 << "% of the view differ by more than 2, max " << d.max
              << "; panels " << panels.fraction * 100 << "%; samples: window " << w.stats["samples"]
              << ", headless " << h.stats["samples"]);
    if (w.stats["samples"] == 0 && h.stats["samples"] == 0) {
      // Same rasteriser, one sample a pixel: the same pixels.
      CHECK(d.fraction < 0.001);
      CHECK(panels.fraction < 0.001);
    } else {
      // Multisampled: the window's back buffer and our blit resolve edge
      // pixels differently (and Xvfb may give fewer samples): edges differ.
      CHECK(d.fraction < 0.02);
      CHECK(panels.fraction < 0.01);
      CHECK(d.mean < 1.0);
    }
  }
}
#endif

#ifdef HEIGHTFACE_GUI_PATH
#include "model/scan/scan_folder.h"

TEST_CASE("gui: the split view shows the training frame's raw scan beside the model", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_split");
  const GuiRun one = run_gui(scan, "--frame 2", work.path(), true, "one");
  const GuiRun split = run_gui(scan, "--frame 2 --split", work.path(), false, "split");
  require_ok(one);
  require_ok(split);
  REQUIRE(split.stats["split"] == true);
  const auto model = hf::pca::load_model(scan / ".heightface" / "model");
  const int scan_frame = model.frames[2].frame;
  CHECK(split.stats["scan_view"]["training_frame"] == 2);
  CHECK(split.stats["scan_view"]["scan_frame"] == scan_frame);
  const hf::ScanFolder folder(scan);
  CHECK(split.stats["scan_view"]["triangles"] == folder.read_frame(scan_frame).mesh.num_faces());
  // The right half of the view shows a face (skin pixels, not background).
  const cv::Rect v = view_rect();
  const cv::Rect right(v.x + v.width / 2 + 4, v.y + 40, v.width / 2 - 8, v.height - 80);
  int face = 0;
  for (int y = right.y; y < right.y + right.height; ++y)
    for (int x = right.x; x < right.x + right.width; ++x) {
      const cv::Vec3b p = split.shot.at<cv::Vec3b>(y, x);  // BGR
      face += p[2] > 120 && p[2] > p[0] + 25;  // reddish skin, not the grey-blue background
    }
  INFO(face << " skin pixels of " << right.area());
  // A sixth to a fifth (16143 with the NCC tracks, 15755 with the
  // affine-refined ones, 12415 with border landmarks, whose model reaches the
  // scan's edge and is framed wider: the framing follows the model); the
  // background alone gives next to none.
  CHECK(face > right.area() / 8);
  CHECK(diff(one.shot, split.shot, right, 8).fraction > 0.2);
}

TEST_CASE("gui: a model built elsewhere (build SCAN -o ELSEWHERE) finds its scan and tracks",
          "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_elsewhere");
  // Its own copy of the tracks (the landmark editor may write them), found
  // only through the model folder's record: no layout tells here.
  fs::copy_file(scan / ".heightface" / "tracks.json", work / "tracks.json");
  hf::pipeline::BuildOptions bo;
  bo.tracks_file = work / "tracks.json";
  bo.topology.image_size = 64;
  const fs::path model = work / "models" / "face";
  hf::pipeline::build_model(scan, model, bo);
  const GuiRun r =
      run_gui(model, "--frame 2 --split --view landmarks", work.path(), true, "elsewhere");
  require_ok(r);
  CHECK(r.output.find("no scan folder") == std::string::npos);
  CHECK(r.output.find("no tracks") == std::string::npos);
  CHECK(r.stats["split"] == true);
  CHECK(r.stats["scan_view"]["training_frame"] == 2);
  CHECK(r.stats["scan_view"]["triangles"].get<int>() > 0);
  CHECK(r.stats["view"]["landmark_editor"] == true);
  const hf::track::Tracks t = hf::track::read_tracks(work / "tracks.json");
  REQUIRE(r.stats["round_trip"].is_object());
  CHECK(r.stats["round_trip"]["tracks"] == t.candidate_errors.size());
}

TEST_CASE("gui: the plots' round-trip histogram counts the tracks file's errors", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_hist");
  const GuiRun r = run_gui(scan, "", work.path(), true, "hist");
  require_ok(r);
  const hf::track::Tracks t = hf::track::read_tracks(scan / ".heightface" / "tracks.json");
  const auto& rt = r.stats["round_trip"];
  REQUIRE(rt.is_object());
  // The histogram shows the error that rejects (max of forward-backward and
  // warp checks) of every candidate the tracker ran, kept and rejected, so
  // the threshold cuts it: the file records them all.
  const std::vector<float>& errors = t.candidate_errors;
  REQUIRE(errors.size() > t.tracks.size());
  CHECK(rt["tracks"] == errors.size());
  int rejected = 0;
  for (float e : errors) rejected += e > t.max_round_trip_error;
  CHECK(rejected > 0);
  CHECK(rt["rejected"] == rejected);
  CHECK(rt["threshold_px"].get<double>() == Approx(t.max_round_trip_error));
  const auto bins = rt["bins"].get<std::vector<int>>();
  const double range = rt["range_px"].get<double>();
  long total = 0;
  for (int b : bins) total += b;
  CHECK(total == static_cast<long>(errors.size()));
  // Each error lands in its bin (the last one holds what lies beyond the range).
  std::vector<int> expect(bins.size(), 0);
  for (float e : errors)
    ++expect[std::min<size_t>(bins.size() - 1, static_cast<size_t>(e / range * bins.size()))];
  CHECK(bins == expect);
}
#endif

#ifdef HEIGHTFACE_GUI_PATH
#include "model/gltf/gltf_io.h"

TEST_CASE("gui: the export dialog writes the model's glTF in the background", "[gui]") {
  REQUIRE_DISPLAY();
  const auto& scan = small_scan();
  const auto model = hf::pca::load_model(scan / ".heightface" / "model");
  hf::test::TempDir work("gui_export");
  const auto out = work / "face.glb";
  const GuiRun r = run_gui(
      scan,
      "--export " + quote(out.string()) + " --export-options lod=4,modes=2,split-signed,quantize",
      work.path(), true, "export");
  require_ok(r);
  REQUIRE(std::filesystem::exists(out));
  const auto& e = r.stats["export"];
  CHECK(e["targets"] == 4);  // two modes, split signed
  CHECK(e["lod"] == 4);
  CHECK(e["quantized"] == true);
  CHECK(e["bytes"].get<std::uintmax_t>() == std::filesystem::file_size(out));
  const hf::gltf::Asset a = hf::gltf::read_gltf(out);
  CHECK(a.mesh.num_targets() == 4);
  CHECK(static_cast<long>(a.mesh.triangles.rows()) == model.topology.triangles.rows() * 16);
  REQUIRE(a.animations.size() == 1);
  CHECK(a.animations[0].duration() == Approx((model.num_frames() - 1) / model.fps).epsilon(1e-3));

  // A bad animation file: the error reaches the GUI's error modal (exit 1 in batch mode).
  const GuiRun bad =
      run_gui(scan,
              "--export " + quote((work / "bad.glb").string()) +
                  " --export-options animation=" + quote((work / "none.json").string()),
              work.path(), true, "bad");
  INFO(bad.output);
  CHECK(bad.status == 1);
  CHECK(bad.output.find("export failed") != std::string::npos);
  CHECK(!std::filesystem::exists(work / "bad.glb"));
}
#endif

#ifdef HEIGHTFACE_GUI_PATH
#include <csignal>
#include <thread>

TEST_CASE("gui: after a crash the autosaved session is offered and recovered", "[gui]") {
  REQUIRE_DISPLAY();
  hf::test::TempDir work("gui_recover");
  const auto scan = work / "scan";
  std::filesystem::copy(small_scan(), scan, std::filesystem::copy_options::recursive);
  const auto file = scan / ".heightface" / "model.recovery.json";
  const auto crash = [&](const std::string& args) {
    // A long headless run that autosaves; killed (SIGKILL, no clean exit) once
    // its autosave is on disk.
    const auto pid_file = work / "pid";
    const std::string cmd = std::string(HEIGHTFACE_GUI_PATH) + " " + quote(scan.string()) + " " +
                            args + " --headless --autosave --frames 1000000 --stats " +
                            quote((work / "crash.json").string()) + " > " +
                            quote((work / "crash.log").string()) + " 2>&1 & echo $! > " +
                            quote(pid_file.string());
    REQUIRE(std::system(cmd.c_str()) == 0);
    const pid_t pid = static_cast<pid_t>(std::stol(hf::read_file(pid_file)));
    for (int i = 0; i < 300 && !std::filesystem::exists(file); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::kill(pid, SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    INFO(hf::read_file(work / "crash.log"));
    REQUIRE(std::filesystem::exists(file));
    CHECK(!std::filesystem::exists(work / "crash.json"));  // it never got to a clean exit
  };

  crash("--mode 0=1.5 --lod 7 --frame -1");
  const GuiRun yes = run_gui(scan, "--recover yes", work.path(), true, "yes");
  require_ok(yes);
  CHECK(yes.output.find("recovered the unsaved session") != std::string::npos);
  CHECK(yes.stats["params_sd"][0].get<double>() == Approx(1.5).margin(1e-4));
  CHECK(yes.stats["lod"] == 7);
  CHECK(!std::filesystem::exists(file));  // consumed

  crash("--mode 0=-1");
  const GuiRun no = run_gui(scan, "--recover no", work.path(), true, "no");
  require_ok(no);
  CHECK(no.stats["params_sd"][0].get<double>() == Approx(0.0));
  CHECK(no.stats["lod"] == 16);
  CHECK(!std::filesystem::exists(file));

  // A batch run that is not asked leaves a recovery file alone; a clean exit of
  // an autosaving run removes its own.
  crash("--mode 0=1");
  const GuiRun leave = run_gui(scan, "", work.path(), true, "leave");
  require_ok(leave);
  CHECK(std::filesystem::exists(file));
  const GuiRun clean = run_gui(scan, "--recover no --autosave", work.path(), true, "clean");
  require_ok(clean);
  CHECK(!std::filesystem::exists(file));
}
#endif

#ifdef HEIGHTFACE_GUI_PATH
TEST_CASE("gui: --keys at a key's time shows the face of those values set with --mode, --control",
          "[gui][anim]") {
  const auto& scan = small_scan();
  hf::test::TempDir work("gui_keys");
  const auto keys = work.write(
      "keys.json", R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 30,
    "curves": [{"mode": 0, "interpolation": "cubic", "keys": [[0.0, 0.0], [0.5, 1.5], [1.0, -1.0]]},
               {"mode": 1, "interpolation": "linear", "keys": [[0.0, -1.0], [0.5, 2.0], [1.0, 1.0]]}],
    "presets": [{"name": "smile", "modes": [1.0]}]})");
  const std::string k = "--keys " + quote(keys.string());
  const GuiRun at = run_gui(scan, k + " --time 0.5", work.path(), true, "at");
  const GuiRun set = run_gui(scan, "--mode 0=1.5 --mode 1=2", work.path(), true, "set");
  const GuiRun before = run_gui(scan, k + " --time 0.2", work.path(), true, "before");
  require_ok(at);
  require_ok(set);
  require_ok(before);
  CHECK(at.stats["params_sd"][0].get<double>() == Approx(1.5).margin(1e-5));
  CHECK(at.stats["params_sd"][1].get<double>() == Approx(2.0).margin(1e-5));
  CHECK(at.stats["timeline"]["curves"] == 2);
  CHECK(at.stats["timeline"]["keys"] == 6);
  CHECK(at.stats["timeline"]["presets"] == 1);
  CHECK(at.stats["timeline"]["duration"].get<double>() == 1.0);
  const PixelDiff same = diff(at.shot, set.shot, view_rect(), 2);
  const PixelDiff other = diff(at.shot, before.shot, view_rect(), 8);
  INFO("at the key vs --mode: " << same.fraction * 100
                                << "% differ; vs 0.2 s: " << other.fraction * 100 << "%");
  CHECK(same.fraction < 0.001);
  CHECK(other.fraction > 0.01);
  // A bad file is an error naming the key path; --time needs --keys.
  const auto bad = work.write(
      "bad.json", R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 30,
    "curves": [{"mode": 0, "interpolation": "smooth", "keys": [[0.0, 0.0]]}]})");
  const GuiRun b = run_gui(scan, "--keys " + quote(bad.string()), work.path(), true, "bad");
  CHECK(b.status == 1);
  CHECK(b.output.find("curves[0].interpolation") != std::string::npos);
  CHECK(run_gui(scan, "--time 1", work.path(), true, "t").status == 2);

  // Local controls (in this test: the scan's model is built once a process).
  const hf::pca::AppearanceModel model = hf::pca::load_model(scan / ".heightface" / "model");
  const hf::pca::LocalControls lc = hf::pca::compute_local_controls(model);
  REQUIRE(lc.num_controls() >= 2);
  const int K = lc.num_controls();

  // --control 0=1.5, as the slider: the mode sliders at 1.5 x column 0.
  const GuiRun slider = run_gui(scan, "--control 0=1.5 --view controls", work.path(), true, "c");
  require_ok(slider);
  REQUIRE(slider.stats["params_sd"].size() == static_cast<size_t>(K));
  for (int k = 0; k < K; ++k)
    CHECK(slider.stats["params_sd"][k].get<double>() ==
          Approx(1.5 * lc.rotation(k, 0)).margin(1e-5));
  CHECK(slider.stats["controls"][0].get<double>() == 1.5);
  CHECK(slider.stats["control_names"][1] == lc.controls[1].name);

  // A control curve and a mode curve: at a key, mode 0's key plus 2 x column 1.
  const auto ckeys = work.write(
      "control_keys.json",
      R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 30,
    "curves": [{"mode": 0, "interpolation": "linear", "keys": [[0.0, 0.0], [0.5, 0.5]]},
               {"control": 1, "name": ")" +
          lc.controls[1].name +
          R"(", "interpolation": "cubic", "keys": [[0.0, 0.0], [0.5, 2.0], [1.0, 0.0]]}]})");
  const GuiRun played =
      run_gui(scan, "--keys " + quote(ckeys.string()) + " --time 0.5", work.path(), true, "k");
  require_ok(played);
  for (int k = 0; k < K; ++k)
    CHECK(played.stats["params_sd"][k].get<double>() ==
          Approx((k == 0 ? 0.5 : 0.0) + 2.0 * lc.rotation(k, 1)).margin(1e-5));
  CHECK(played.stats["controls"][1].get<double>() == Approx(2.0));
}
#endif
