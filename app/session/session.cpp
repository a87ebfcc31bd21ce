// Opening, building and loading models in the background; playback; the
// parameters. Everything here runs on the GL thread except Job workers.
#include "app/session/session.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "engine/render/model_interop.h"
#include "model/core/error.h"
#include "model/geom/lod.h"
#include "model/pca/masked_fill.h"
#include "model/pca/model_io.h"
#include "model/pipeline/build.h"
#include "model/pipeline/project_paths.h"
#include "model/track/tracks.h"

namespace hf::gui {

namespace fs = std::filesystem;

namespace {

// The height view's colour range: the 95th percentile of |mean height| over
// the face (a fixed range saturates on faces whose coarse mesh stands far off
// the scan), at least 0.5 mm, rounded up to 0.5 mm.
float height_range(const engine::FaceData& f) {
  std::vector<float> h;
  if (f.mean_height.type() != CV_32FC1) return 3.0f;
  for (int y = 0; y < f.mean_height.rows; ++y)
    for (int x = 0; x < f.mean_height.cols; ++x)
      if (f.mask.empty() || f.mask.at<uchar>(y, x) == 0)
        h.push_back(std::abs(f.mean_height.at<float>(y, x)));
  if (h.empty()) return 3.0f;
  auto p95 = h.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(h.size() - 1));
  std::nth_element(h.begin(), p95, h.end());
  return std::max(0.5f, std::ceil(*p95 * 2.0f) / 2.0f);
}

// Loads a model folder and converts it for the renderer (CPU work: the
// substitutes' fills), on the worker thread. A folder with its masked fill
// prepared is read in steps: the preview (the mean face) goes to the GL
// thread as soon as it is in, then each mode's layer as it is decoded (in
// mode order, on every core), so the first frame waits for 3 of the 2K + 3
// images only.
LoadedModel load(const fs::path& model_dir, const fs::path& scan_dir, const Progress& progress,
                 LoadJob& job) {
  progress.step("loading the model", 0.0);
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  pca::ModelReading r = pca::read_model_start(model_dir);
  pca::AppearanceModel& am = r.model;
  const int K = am.num_modes();
  const Eigen::Index M = am.num_texels();
  const bool no_masked = am.mask.empty() || cv::countNonZero(am.mask) == 0;
  const bool stepped = K > 0 && (no_masked || pca::masked_fill_matches(am.masked_fill, am, {}));
  LoadedModel m;
  m.model_dir = model_dir;
  // For the landmark editor, the split view and the plots.
  const pipeline::ModelSources sources = pipeline::model_sources(model_dir);
  m.scan_dir = scan_dir.empty() ? sources.scan_dir : scan_dir;
  m.tracks = sources.tracks;
  if (!stepped) {  // no prepared fill (an older folder): it needs every mode, so read them all
                   // first
    am.texture_modes.resize(3 * M, K);
    am.height_modes.resize(M, K);
    for (int k = 0; k < K; ++k) {
      progress.step("loading the modes", 0.6 * k / K);
      pca::read_model_mode(r, k, am.texture_modes.col(k).data(), am.height_modes.col(k).data());
    }
    const auto t1 = std::chrono::steady_clock::now();
    progress.step("preparing the GPU data", 0.6);
    m.face = engine::face_data_from_model(am);
    m.model = std::make_shared<pca::AppearanceModel>(std::move(am));
    m.read_s = seconds(t0, t1);
    m.prepare_s = seconds(t1, std::chrono::steady_clock::now());
    progress.step("uploading", 1.0);
    return m;
  }
  const pca::MaskedFill empty_fill;
  const pca::MaskedFill& fill = no_masked ? empty_fill : am.masked_fill;
  {
    LoadedModel preview = m;
    preview.complete = false;
    preview.face = engine::face_data_without_modes(am, fill);
    preview.model = std::make_shared<pca::AppearanceModel>(am);  // no mode images: small
    preview.read_s = seconds(t0, std::chrono::steady_clock::now());
    job.with_stream([&](LoadStream& st) { st.preview = std::move(preview); });
  }
  am.texture_modes.resize(3 * M, K);
  am.height_modes.resize(M, K);
  std::atomic<int> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    try {
      for (int k; !failed && (k = next++) < K;) {
        progress.check_cancel();
        float* t = am.texture_modes.col(k).data();
        float* h = am.height_modes.col(k).data();
        pca::read_model_mode(r, k, t, h);
        cv::Mat layer = engine::face_mode_layer(am, fill, k, t, h);
        job.with_stream([&](LoadStream& st) { st.layers.push_back({k, std::move(layer)}); });
        progress.step("loading the modes", 0.1 + 0.9 * (++done) / K);
      }
    } catch (...) {
      failed = true;
      std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  const int n = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
  std::vector<std::thread> threads;
  for (int i = 1; i < n; ++i) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  m.model = std::make_shared<pca::AppearanceModel>(std::move(am));
  m.read_s = seconds(t0, std::chrono::steady_clock::now());
  return m;  // m.face empty: the GL thread keeps the preview's
}

// Builds the model from `tracks` where they exist (a rebuild after landmark
// edits); else the build tracks and saves the tracks beside the model
// (pipeline::tracks_beside) for the landmark editor and later rebuilds.
void build(const fs::path& scan_dir, const fs::path& model_dir, const fs::path& tracks,
           const Progress& progress) {
  pipeline::BuildOptions o;
  if (!tracks.empty() && fs::exists(tracks))
    o.tracks_file = tracks;
  else
    o.save_tracks = pipeline::tracks_beside(model_dir);
  pipeline::build_model(scan_dir, model_dir, o, progress);
}

}  // namespace

void Session::open(const fs::path& input) {
  if (job && !job->done()) {
    report("a job is already running: cancel it first");
    return;
  }
  fs::path model_dir, scan_dir, tracks;
  Prepare prepare = Prepare::Nothing;
  std::string title;
  if (input.empty()) {
    const pipeline::Demo demo = pipeline::demo_folders();
    scan_dir = demo.scan;
    model_dir = demo.model;
    prepare = Prepare::Demo;
    title = pipeline::demo_work(demo).build
                ? "Building the demo (once; cached in " + demo.dir.string() + ")"
                : "Loading the demo";
  } else if (pipeline::is_model_dir(input)) {
    model_dir = input;  // its scan folder: what model.json records, else the layout (load)
    title = "Loading " + input.filename().string();
  } else {
    scan_dir = input;
    model_dir = pipeline::app_model_dir(input);
    // A first build reuses tracks kept from an earlier model.
    tracks = pipeline::tracks_beside(model_dir);
    const bool need_build = !pipeline::is_model_dir(model_dir);
    if (need_build) prepare = Prepare::Build;
    title =
        (need_build ? "Building a model of " : "Loading the model of ") + input.filename().string();
  }
  start(title, model_dir, scan_dir, tracks, prepare);
}

void Session::rebuild() {
  if (!loaded || loaded->scan_dir.empty()) return;
  if (job && !job->done()) {
    report("a job is already running: cancel it first");
    return;
  }
  start("Rebuilding the model of " + loaded->scan_dir.filename().string(), loaded->model_dir,
        loaded->scan_dir, loaded->tracks, Prepare::Build);
}

void Session::start(const std::string& title, const fs::path& model_dir, const fs::path& scan_dir,
                    const fs::path& tracks, Prepare prepare) {
  job = std::make_unique<LoadJob>(title);
  job->start([model_dir, scan_dir, tracks, prepare](const Progress& progress, LoadJob& j) {
    double at = 0.0;
    if (prepare == Prepare::Demo) {
      if (pipeline::prepare_demo(pipeline::demo_folders(), progress.sub(0.0, 0.9)).build) at = 0.9;
    } else if (prepare == Prepare::Build) {
      build(scan_dir, model_dir, tracks, progress.sub(0.0, 0.9));
      at = 0.9;
    }
    return load(model_dir, scan_dir, progress.sub(at, 1.0), j);
  });
}

void Session::tick(double dt) {
  poll_export();
  if (job) poll_job();
  if (!loaded) return;
  const auto& frames = loaded->model->frames;
  if (playback.playing && !frames.empty()) {
    const double fps = loaded->model->fps > 0 ? loaded->model->fps : 30.0;
    playback.time += dt * playback.speed;
    const double length = frames.size() / fps;
    if (playback.time >= length)
      playback.time = playback.loop ? std::fmod(playback.time, length) : length - 1e-6;
    if (!playback.loop && playback.time >= length - 1e-6) playback.playing = false;
    show_frame(
        std::clamp(static_cast<int>(playback.time * fps), 0, static_cast<int>(frames.size()) - 1));
  }
  tick_controls();
  tick_timeline(dt);
  if (auto_lod) apply_lod();
  update_scan_side();
  autosave();
}

void Session::poll_job() {
  std::optional<LoadedModel> preview =
      job->with_stream([](LoadStream& st) { return std::exchange(st.preview, std::nullopt); });
  if (preview) {
    try {
      timing.mark("mean read (worker " + std::to_string(preview->read_s) + " s)");
      upload(std::move(*preview));
      check_recovery();
      timing.mark("mean uploaded");
      if (timing.load_s < 0) timing.load_s = timing.since_start();
    } catch (const std::exception& e) {
      report(std::string("cannot show the model: ") + e.what());
      job->cancel();
    }
  }
  // Mode layers, in the order decoded, a few milliseconds' worth a frame (an
  // upload copies 16 R^2 bytes) so the window stays responsive.
  const auto t0 = std::chrono::steady_clock::now();
  while (renderer && loaded && !loaded->complete) {
    std::optional<ModeLayer> l = job->with_stream([](LoadStream& st) -> std::optional<ModeLayer> {
      if (st.layers.empty()) return std::nullopt;
      ModeLayer front = std::move(st.layers.front());
      st.layers.erase(st.layers.begin());
      return front;
    });
    if (!l) break;
    renderer->upload_mode(l->mode, l->layer);
    if (!modes_loading() && timing.all_modes_s < 0) {
      timing.all_modes_s = timing.since_start();
      timing.mark("all modes uploaded");
    }
    if (std::chrono::steady_clock::now() - t0 > std::chrono::milliseconds(8)) break;
  }
  if (!job->done()) return;
  if (job->error().empty() && job->with_stream([](LoadStream& st) { return !st.layers.empty(); }))
    return;  // layers left: uploaded on the next frames
  std::string error;
  std::optional<LoadedModel> result = job->take(&error);
  job.reset();
  if (!result && loaded && !loaded->complete) {
    // A stepped read that stopped (cancelled, failed) leaves a model without
    // its modes: not shown.
    renderer.reset();
    loaded.reset();
  }
  if (!error.empty() && error != "cancelled") report(error);
  if (!result) return;
  try {
    if (loaded && !loaded->complete && result->face.image_size == 0) {
      loaded->model = std::move(result->model);  // the complete model; the renderer has its modes
      loaded->complete = true;
      timing.mark("model complete (worker " + std::to_string(result->read_s) + " s)");
      return;
    }
    timing.mark("model read (worker " + std::to_string(result->read_s) + " s, prepare " +
                std::to_string(result->prepare_s) + " s)");
    upload(std::move(*result));
    check_recovery();
    timing.mark("uploaded");
    if (timing.load_s < 0) timing.load_s = timing.since_start();
    if (timing.all_modes_s < 0) timing.all_modes_s = timing.load_s;
  } catch (const std::exception& e) {
    report(std::string("cannot show the model: ") + e.what());
  }
}

void Session::upload(LoadedModel m) {
  renderer = std::make_unique<engine::FaceRenderer>(m.face);
  ++view_objects;
  grids.clear();
  // A new model: new controls (a computation still running for the old one
  // is left to finish on its thread, not waited for).
  if (controls.job) controls.retired.push_back(std::move(controls.job));
  controls.controls.reset();
  controls.values.clear();
  controls.status.clear();
  controls.script_done = false;
  loaded = std::move(m);
  const auto& model = *loaded->model;
  // Mean coarse edge (mm) of the mean shape, for the automatic LOD.
  double sum = 0;
  int n = 0;
  for (const auto& t : loaded->face.triangles)
    for (int c = 0; c < 3; ++c) {
      sum += glm::length(loaded->face.mean_shape[t[c]] - loaded->face.mean_shape[t[(c + 1) % 3]]);
      ++n;
    }
  mean_edge_mm = n ? static_cast<float>(sum / n) : 10.0f;
  draw.height_range_mm = height_range(loaded->face);
  params.assign(static_cast<size_t>(model.num_modes()), 0.0f);
  for (const auto& [i, v] : options.modes)
    if (i >= 0 && i < model.num_modes()) params[i] = v * loaded->face.sd[i];
  renderer->set_params(params);
  // At about the panel's width (330 px), not R: it is redrawn every
  // synthesis (a slider drag's every frame), 3.9 ms of CPU at R = 512.
  image_view = std::make_unique<engine::ImageView>(std::min(model.image_size(), 320));
  image_view_shown = {};
  if (scan.pending.valid()) scan.pending.wait();
  scan.pending = {};
  scan.view.reset();
  scan.folder.reset();
  scan.shown = scan.pending_frame = -1;
  scan.status.clear();
  if (options.split) scan.on = true;
  frame_camera();
  round_trip = {};
  if (const fs::path& t = loaded->tracks;
      !loaded->scan_dir.empty() && !t.empty() && fs::exists(t)) {
    try {
      set_round_trip(track::read_tracks(t), t.string());
    } catch (const std::exception& e) {
      report("cannot read the tracks for the plots: " + std::string(e.what()));
    }
  }
  apply_lod();
  if (options.frame >= 0) show_frame(options.frame);
  open_timeline();
}

void Session::set_params(const std::vector<float>& p) {
  params = p;
  if (renderer) renderer->set_params(params);
}

void Session::reset_params() {
  frame = -1;
  playback.playing = false;
  set_params(std::vector<float>(params.size(), 0.0f));
  fold_controls();
}

void Session::random_params(unsigned seed) {
  if (!loaded) return;
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<float> p(params.size());
  // A plausible sample: each parameter ~ N(0, eigenvalue), clipped at 3 sd.
  for (size_t k = 0; k < p.size(); ++k) p[k] = std::clamp(g(rng), -3.0f, 3.0f) * loaded->face.sd[k];
  frame = -1;
  playback.playing = false;
  set_params(p);
  fold_controls();  // the face is all modes (ControlsState)
}

void Session::show_frame(int f) {
  if (!loaded) return;
  const auto& frames = loaded->model->frames;
  if (f < 0 || f >= static_cast<int>(frames.size())) return;
  frame = f;
  const Eigen::VectorXf& b = frames[f].params;
  set_params(std::vector<float>(b.data(), b.data() + b.size()));
  fold_controls();  // the face is all modes (ControlsState)
}

const engine::GridData& Session::grid(int level) {
  auto it = grids.find(level);
  if (it == grids.end())
    it = grids
             .emplace(level,
                      engine::grid_from_lod(geom::build_lod_grid(loaded->model->topology, level)))
             .first;
  return it->second;
}

void Session::apply_lod() {
  if (!renderer) return;
  int level = lod;
  if (auto_lod)
    level = engine::auto_lod(mean_edge_mm, camera.pixels_per_mm(static_cast<float>(viewport[3])));
  level = std::clamp(level, 1, 64);
  if (auto_lod) lod = level;
  if (renderer->grid_level() != level) renderer->set_grid(grid(level));
}

void Session::frame_camera() {
  if (!renderer) return;
  const float w = scan.on ? viewport[2] * 0.5f : static_cast<float>(viewport[2]);
  camera.frame(renderer->bounds_min(), renderer->bounds_max(),
               viewport[3] > 1 ? w / static_cast<float>(viewport[3]) : 1.0f);
}

void Session::set_round_trip(const track::Tracks& tracks, const std::string& source) {
  round_trip = {};
  round_trip.source = source;
  round_trip.threshold = tracks.max_round_trip_error;
  if (!tracks.candidate_errors.empty()) {
    // Every candidate the tracker ran: what the threshold cut.
    round_trip.errors = tracks.candidate_errors;
    round_trip.all_candidates = true;
    for (float e : tracks.candidate_errors) round_trip.rejected += e > tracks.max_round_trip_error;
    return;
  }
  for (const auto& t : tracks.tracks) {
    // What rejects (max of forward-backward and scale disagreement); files
    // from before that measure have only the round trip.
    round_trip.errors.push_back(t.error > 0 ? t.error : t.round_trip_error);
    round_trip.rejected += t.status == track::TrackStatus::Rejected;
  }
}

int Session::scan_frame() const {
  if (!loaded || loaded->model->frames.empty()) return -1;
  if (frame >= 0) return frame;
  return std::max(scan.shown, 0);
}

void Session::update_scan_side() {
  if (!scan.on || !loaded) return;
  if (scan.pending.valid() &&
      scan.pending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    try {
      engine::ScanMeshData d = scan.pending.get();
      scan.view = std::make_unique<engine::ScanView>(d);
      ++view_objects;
      scan.shown = scan.pending_frame;
      scan.status.clear();
    } catch (const std::exception& e) {
      scan.status = e.what();
      scan.shown = scan.pending_frame;  // do not retry the same frame
    }
    scan.pending = {};
  }
  const int f = scan_frame();
  if (f < 0 || scan.pending.valid() || (f == scan.shown && (scan.view || !scan.status.empty())))
    return;
  if (loaded->scan_dir.empty()) {
    scan.status = "no scan folder for this model";
    scan.shown = f;
    return;
  }
  try {
    if (!scan.folder) scan.folder = std::make_shared<const ScanFolder>(loaded->scan_dir);
  } catch (const std::exception& e) {
    scan.status = e.what();
    scan.shown = f;
    return;
  }
  const int index = loaded->model->frames[f].frame;  // position in the scan sequence
  scan.pending_frame = f;
  scan.pending = std::async(std::launch::async, [folder = scan.folder, index] {
    const Frame fr = folder->read_frame(index);
    return engine::scan_mesh_from_frame(fr.mesh, fr.texture);
  });
}

glm::mat4 Session::scan_matrix(int f) const {
  // model = pose^-1(frame): x_model = R^T (x_frame - t) / scale.
  const pca::Pose& p = loaded->model->frames[f].pose;
  glm::mat4 inv(1.0f);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) inv[c][r] = static_cast<float>(p.R(c, r) / p.scale);
  const Eigen::Vector3d t = -(p.R.transpose() * p.t) / p.scale;
  for (int r = 0; r < 3; ++r) inv[3][r] = static_cast<float>(t[r]);
  // The face is drawn at pose_matrix() (identity, or the frame's pose when
  // the head pose is on, for the shown frame): the scan goes the same way.
  glm::mat4 pose = glm::mat4(1.0f);
  if (playback.rigid_pose && frame == f) pose = pose_matrix();
  return pose * inv;
}

glm::mat4 Session::pose_matrix() const {
  if (loaded && frame < 0) {
    // The timeline's head pose (about the model's origin, as the export's node).
    const auto& p = timeline.pose;
    if (std::all_of(p.begin(), p.end(), [](float v) { return v == 0.0f; })) return glm::mat4(1.0f);
    const Eigen::Matrix3f R = anim::pose_rotation(p).toRotationMatrix();
    glm::mat4 m(1.0f);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) m[c][r] = R(r, c);
    m[3] = glm::vec4(p[3], p[4], p[5], 1.0f);
    return m;
  }
  if (!playback.rigid_pose || !loaded || frame < 0) return glm::mat4(1.0f);
  const pca::Pose& p = loaded->model->frames[frame].pose;
  glm::mat4 m(1.0f);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] = static_cast<float>(p.scale * p.R(r, c));
  for (int r = 0; r < 3; ++r) m[3][r] = static_cast<float>(p.t[r]);
  // Keep the face where the camera looks: remove the mean pose's translation.
  glm::vec3 mean_t(0.0f);
  for (const auto& fr : loaded->model->frames)
    mean_t += glm::vec3(float(fr.pose.t[0]), float(fr.pose.t[1]), float(fr.pose.t[2]));
  mean_t /= static_cast<float>(std::max<size_t>(1, loaded->model->frames.size()));
  return glm::translate(glm::mat4(1.0f), -mean_t) * m;
}

}  // namespace hf::gui
