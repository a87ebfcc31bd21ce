#pragma once
// The GUI's state and work, without ImGui: the loaded model and its GPU
// copy, playback, the camera, the editors (mask, landmarks, timeline) with
// their undo, the background jobs, export, crash recovery. The GUI
// (app/gui/) sets up the window, calls Session::tick() every frame and draws
// the session with its panels, which only read it and call it; the tests
// (tests/session/) drive it directly on a headless GL context. Library
// heightface_session: it links model/ and engine/, not ImGui.
#include <array>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/session/job.h"
#include "engine/render/camera.h"
#include "engine/render/face_renderer.h"
#include "engine/render/image_view.h"
#include "engine/render/offscreen.h"
#include "engine/render/scan_view.h"
#include "model/anim/edit.h"
#include "model/export/model_export.h"
#include "model/pca/appearance_model.h"
#include "model/pca/local_controls.h"
#include "model/pipeline/texture_folds.h"
#include "model/scan/scan_folder.h"
#include "model/track/edit.h"
#include "model/track/scan_input.h"

namespace hf::gui {

// A scripted landmark drag (--drag-landmark NAME:FRAME:X,Y): landmark NAME
// dropped at texture pixel (X, Y) of frame FRAME, through the editor's own
// drop (landmark_drop), as a mouse drag would.
struct LandmarkDrag {
  std::string name;
  int frame = 0;
  float x = 0, y = 0;
};

// --view: how the window is set up once the model is shown (the handle for
// screenshots of every view). Comma-separated items:
//   shading=textured|clay|height|normals, light=off, wireframe, coarse,
//   image=texture|height|mask (the mean-shape image panel),
//   landmarks (open the landmark editor on the shown frame),
//   mask-disc=X:Y:R (paint a disc of radius R texels at texel (X, Y) into the
//   mask editor and preview the substitutes, as the brush and the
//   "Preview substitutes" button do),
//   panels=off (the 3D view alone, over the whole window: no menu, no panels;
//   a clean picture of the face, and what tools/render-threejs compares with).
struct ViewSettings {
  int shading = -1;  // engine::Shading, -1: unchanged
  bool light_off = false, wireframe = false, coarse = false;
  int image = -1;  // ImagePanel, -1: unchanged
  bool landmarks = false;
  bool coverage = false;                         // the landmark editor's bare-area overlay
  bool timeline = false;                         // open the (collapsed) timeline
  bool controls = false;                         // the Modes window's Controls tab
  bool panels = true;                            // false: the 3D view alone
  std::vector<std::array<float, 3>> mask_discs;  // X, Y, R in mean-shape texels
};
// Throws hf::Error naming the bad item.
ViewSettings parse_view_settings(const std::string& text);

// The user's command-line options.
struct Options {
  std::filesystem::path input;       // SCAN_DIR or MODEL_DIR; empty: the demo
  std::filesystem::path screenshot;  // save the window after `frames` frames, then exit
  int frames = 30;
  std::vector<std::pair<int, float>> modes;  // --mode i=v (in standard deviations)
  // --control i=v: local control i to v sd once the controls are computed, as
  // dragging its slider does (the Controls tab).
  std::vector<std::pair<int, float>> controls;
  int lod = 16;
  int frame = -1;  // --frame F: show training frame F
  bool auto_lod = false;
  int width = 1280, height = 720;
  bool split = false;                 // --split: the original scan frame beside the model
  bool headless = false;              // EGL, no window: render into an offscreen target
  int msaa = -1;                      // samples of the window (or offscreen target); -1: auto
                                      // (4 on a GPU, 0 on a software rasteriser like llvmpipe)
  ViewSettings view;                  // --view, applied once the model is shown
  std::filesystem::path export_path;  // --export FILE: export (as the dialog does) once shown
  std::string export_options;         // --export-options lod=L,modes=K,animation=A,...
  // --keys FILE: the timeline's animation (heightface-keys); --time T shows
  // it at T seconds; --play plays it (looping) from there.
  std::filesystem::path keys;
  double time = -1.0;
  bool play = false;
  // A batch run: a screenshot or headless (no person to answer a modal).
  bool batch() const { return headless || !screenshot.empty(); }
};

// The handles of the UI tests and benchmarks: what a person never needs, kept
// out of the user's options (the usage lists them apart).
struct TestHooks {
  std::filesystem::path stats;      // write a JSON of what was shown (tests, benches)
  std::vector<LandmarkDrag> drags;  // --drag-landmark, done once the model is shown
  bool autosave_batch = false;      // --autosave: batch runs autosave too
  // Animation for benchmarks, once the model is shown: --sweep-mode I moves
  // mode I every frame as a slider drag does (-2..+2 sd and back, 0.1 sd a
  // frame); --orbit turns the camera every frame.
  int sweep_mode = -1;
  bool orbit = false;
  // --recover yes|no answers the modal; ask shows it even in a batch run
  // (which otherwise leaves a recovery file alone).
  enum class Recover { Default, Ask, Yes, No } recover = Recover::Default;
};

struct CommandLine {
  Options options;
  TestHooks hooks;
  bool help = false;  // --help
};

// Parses argv; throws hf::Error naming the bad argument.
CommandLine parse_options(int argc, char** argv);

// A model loaded on a worker thread, ready to upload on the GL thread.
struct LoadedModel {
  // The model folder, and its scan folder and tracks file (pipeline::model_sources:
  // what model.json records, else the layout; empty when not found). The
  // tracks file is edited by the landmark editor and read by every rebuild.
  std::filesystem::path model_dir, scan_dir, tracks;
  std::shared_ptr<const pca::AppearanceModel> model;
  engine::FaceData face;
  // False for the preview of a model read in steps (pca::read_model_start):
  // `model` has no mode images yet (the renderer gets them one by one), so
  // what needs them (export, the mask preview) waits for the complete one.
  bool complete = true;
  double read_s = 0, prepare_s = 0;  // worker time: reading the folder, converting for the GPU
};

// A mode layer decoded on the worker for FaceRenderer::upload_mode.
struct ModeLayer {
  int mode = 0;
  cv::Mat layer;  // R x R CV_32FC4
};

// What the stepped read hands the GL thread while it runs: the preview (the
// model without its mode images, as soon as the mean is in), then each mode's
// layer as it is decoded. The job's result is the complete model.
struct LoadStream {
  std::optional<LoadedModel> preview;
  std::vector<ModeLayer> layers;
};
// A build and/or load of a model, and an export.
using LoadJob = Job<LoadedModel, LoadStream>;
using ExportJob = Job<exports::ModelExportReport>;
using ControlsJob = Job<pca::LocalControls>;

// The model's local controls (controls.cpp; the Modes window's Controls tab):
// computed on a worker once per model, when first wanted (a windowed run at
// once; a batch run when its script or keys use them).
//
// The rule between the two kinds of slider: the face (the mode sliders, sd)
// is the modes' own part plus rotation * `values`, the control layer, as the
// keyframe file adds a control curve to the mode curves. Dragging control i
// by d moves the face by rotation.col(i) * d (the mode sliders follow; the
// modes' own part stays); dragging a mode changes its own part (the controls
// stay). A key on mode k holds its own part, a key on control i holds
// values[i]: keying the sliders and evaluating the keys gives back the face.
// A training frame, a random face or Reset zero the control layer (the face
// is then all modes); "From the face" makes it all controls (values =
// rotation^T face, own part 0; the face does not move).
struct ControlsState {
  std::unique_ptr<ControlsJob> job;
  std::vector<std::unique_ptr<ControlsJob>> retired;   // jobs of models gone, left to finish
  std::shared_ptr<const pca::LocalControls> controls;  // null until computed
  std::vector<float> values;                           // the control layer (sd), K once computed
  std::vector<float> recovered;  // a recovered session's control layer, set once they are computed
  bool wanted = false;
  bool select_tab = false;   // show the Controls tab on the next frame (--view controls)
  bool script_done = false;  // --control applied
  std::string status;        // what the tab shows (computing, the time taken, the error)
};

enum class ImagePanel { Texture, Height, Mask };

// The landmark editor's state: the scan's textures (as the tracker sees
// them), the tracks under edit with undo/redo, the file they autosave to.
struct Session;

struct LandmarkEditor {
  std::unique_ptr<ScanFolder> folder;
  std::unique_ptr<track::ScanTrackingInput> input;
  std::unique_ptr<track::TrackEditor> editor;
  std::filesystem::path tracks_file;
  int frame = 0;
  int selected = -1, dragging = -1;
  Eigen::Vector2f drag_pos = Eigen::Vector2f::Zero();
  std::unique_ptr<engine::Texture> texture;  // the shown frame, RGB
  int texture_frame = -1;
  int edits = 0;
  std::string status;
  bool expand = false;  // open the (collapsed) window on the next frame (--view landmarks)
  // The overlay of where the frame's landmarks leave the face bare
  // (track::coverage_map), recomputed when the frame or the tracks change.
  bool show_coverage = false;
  std::unique_ptr<engine::Texture> coverage_texture;  // RGBA, the texture's size
  int coverage_frame = -1, coverage_edits = -1;
  std::string coverage_text;
  cv::Mat mask;  // the scan's mask.png (frame 0's texture), empty when none
  // The coarse triangles the build will leave turned over in the texture
  // (pipeline::texture_folds): the frames to correct, marked under the frame
  // slider, and the current frame's triangles drawn red; recomputed after
  // every edit. folds_note: why they are not shown, when not.
  pipeline::TextureFolds folds;
  int folds_edits = -1;
  std::string folds_note;
};

// Opens the landmark editor on the loaded model's scan folder and tracks.
// Throws hf::Error when the model has none.
void open_landmark_editor(Session& app);
// Writes the tracks under edit to the tracks file (atomically) after an edit,
// undo or redo; the plots follow.
void save_landmarks(Session& app);
// The bare-area overlay of the editor's frame (texture_bgr: its texture):
// red where no landmark kept in the frame lies within the coverage reach,
// orange where only weak ones do; recomputed when the frame or the tracks change.
void update_coverage(LandmarkEditor& e, const cv::Mat& texture_bgr);
// The editor's texture folds for the tracks under edit and the loaded model's
// coarse mesh, when the tracks changed since they were last found.
void update_texture_folds(Session& app);
// Drops landmark `index` at `pos` (texture pixels) on the editor's current
// frame, as releasing a mouse drag does: sets it (locked; the frames around
// re-tracked) and autosaves the tracks file atomically. Returns false (no
// edit) for a move under a quarter pixel; throws hf::Error from the editor.
bool landmark_drop(Session& app, int index, const Eigen::Vector2f& pos);
// Shows the model with `mask` (R x R CV_8UC1, 255 masked) as the mask
// editor's preview does: the same modes, the masked texels substituted.
void apply_mask(Session& app, const cv::Mat& mask);

// The original scan frame beside the model (View menu): the training
// frame's raw mesh and texture, read on a worker thread when the frame changes.
struct ScanSide {
  bool on = false;
  std::shared_ptr<const ScanFolder> folder;
  std::unique_ptr<engine::ScanView> view;
  int shown = -1;          // training frame shown (model->frames index)
  int pending_frame = -1;  // training frame being read
  std::future<engine::ScanMeshData> pending;
  std::string status;
};

// The timeline (panel_timeline.cpp, timeline.cpp): the authored animation
// under edit (model/anim: keys, undo, transport, recorder), the head pose
// sliders, the selected key, the presets' blend, and the keys file.
struct Timeline {
  anim::KeyEditor editor;
  anim::Transport transport;
  anim::Recorder recorder;
  bool apply = false;  // set the sliders from the curves this frame (the time or the keys changed)
  std::array<float, anim::kPoseChannels> pose{};  // the head pose now: degrees, mm
  anim::Target selected{};
  double selected_t = -1.0;  // the selected key's time; < 0: none
  bool dragging = false;
  std::filesystem::path file;  // the keys file loaded or saved last
  int autosaved_version = 0;   // editor.version() last autosaved
  int preset = -1;             // the preset the blend slider goes toward
  float blend = 0.0f;
  std::vector<float> blend_from;  // sd, the sliders when the blend started
  bool expand = false;            // open the collapsed window (--view timeline)
  std::string status;
};

struct Session {
  Options options;
  TestHooks hooks;

  // The model and its GPU copy.
  std::optional<LoadedModel> loaded;
  std::unique_ptr<engine::FaceRenderer> renderer;
  std::map<int, engine::GridData> grids;  // LOD grids built so far (CPU copies)
  std::vector<float> params;              // K parameters (model units)
  float mean_edge_mm = 10.0f;

  // Playback of the training trajectory (the Playback window).
  struct Playback {
    bool playing = false, loop = true;
    bool rigid_pose = false;  // the frames' head pose too
    float speed = 1.0f;
    double time = 0.0;  // seconds into the sequence
  } playback;
  int frame = -1;  // shown training frame, -1: free sliders

  // View.
  engine::OrbitCamera camera;
  engine::DrawOptions draw;
  int lod = 16;
  bool auto_lod = false;
  int viewport[4] = {0, 0, 1, 1};  // x, y, w, h of the 3D view in the window (GL pixels)
  std::unique_ptr<engine::ImageView> image_view;
  ImagePanel image_panel = ImagePanel::Texture;
  struct {
    int generation = -1, kind = -1;
    float range = -1.0f;
  } image_view_shown;  // what image_view holds (reset with each new renderer)

  // Mask editing (mean-shape image space; applied to the preview renderer).
  struct MaskEdit {
    bool paint = true;  // left button paints (false: erases)
    float brush_px = 8.0f;
    bool dirty = false;  // edited since the model's mask
    cv::Mat edit;        // the mask under edit (R x R CV_8UC1), empty until the mask view opens
    int version = 0;     // bumped by every stroke (the autosave's cue)
  } mask;

  LandmarkEditor landmarks;
  ScanSide scan;
  Timeline timeline;
  ControlsState controls;
  // --- controls.cpp
  // Starts computing the controls when wanted, collects them (GL thread, once a frame).
  void tick_controls();
  const pca::LocalControls* local_controls() const { return controls.controls.get(); }
  // The modes' own part (sd): the face less rotation * the control layer.
  std::vector<float> own_modes_sd() const;
  // Control i to v sd, as its slider: the face moves by rotation.col(i) * (v - old).
  void set_control(int i, float v);
  // The control layer to v (K), the own part kept: the face moves accordingly.
  void set_controls(const std::vector<float>& v);
  // Zeroes the control layer, the face unchanged (its own part takes it).
  void fold_controls();
  // The control layer takes the whole face (values = rotation^T face), the face unchanged.
  void controls_from_face();
  // The keys to write: the animation under edit, its control curves named (anim::name_controls).
  anim::Animation keys_to_write() const;
  // --- timeline.cpp
  std::vector<float> params_sd() const;  // the sliders (sd)
  void set_params_sd(const std::vector<float>& v);
  // Sets the sliders and the head pose from the animation at the playhead
  // (modes the recorder is taking from the user excepted).
  void apply_timeline();
  // Advances the playhead, records, applies (once a frame, from tick()).
  void tick_timeline(double dt);
  // Keys from the sliders at the playhead: every mode and pose channel, or one target.
  void key_sliders(const anim::Target* only = nullptr);
  // Reads a keys file into the timeline (one undo step); throws hf::Error.
  void load_keys(const std::filesystem::path& path);
  void save_keys(const std::filesystem::path& path);
  // After a model is shown: --keys, or the authored animation autosaved beside it.
  void open_timeline();
  void autosave_keys();
  // The tracks' round-trip errors (px) for the plots, from the tracks file.
  struct RoundTrip {
    std::vector<float> errors;  // one per track the tracker ran (kept and rejected)
    float threshold = 1.0f;     // the rejection threshold used
    int rejected = 0;
    bool all_candidates =
        false;  // errors of every candidate tracked (tracker.candidate_errors), not only the kept
    std::string source;  // the file, empty when there is none
  } round_trip;
  void set_round_trip(const track::Tracks& tracks, const std::string& source);

  // Where the frame is drawn: 0 the window, else the headless target's framebuffer.
  unsigned target_framebuffer = 0;
  // The 3D view's last image (single-sample targets only): a frame in which
  // nothing it shows changed copies it instead of drawing ~100k triangles
  // again (viewport.cpp). `key` is what it shows.
  struct ViewCache {
    std::unique_ptr<engine::OffscreenTarget> target;
    struct Key {
      glm::mat4 view_proj{0.0f}, pose{0.0f}, view{0.0f};
      engine::DrawOptions draw;
      int objects = -1;  // Session::view_objects
      int generation = -1, width = 0, height = 0;
      bool split = false;
      int scan_shown = -1;
      bool operator==(const Key&) const = default;
    } key;
    int reused = 0, drawn = 0;  // frames (for --stats)
  } view_cache;
  // Bumped whenever the renderer or the scan view is replaced (a new object
  // may reuse the old one's address and generation counts).
  int view_objects = 0;
  bool script_done = false;  // the options' scripted actions have run

  // Export (File > Export glTF): the dialog's settings, the running job, the last outcome.
  // The settings are heightface-cli export's (model/export/model_export.h);
  // animation Authored takes the timeline's keys at the start.
  struct Export {
    exports::ModelExportOptions settings;
    bool dialog = false;
    std::unique_ptr<ExportJob> job;
    std::string status;
    nlohmann::json report;  // the last successful export (for --stats)
  } exporting;
  // Starts exporting the loaded model with `s` on a worker thread.
  void start_export(exports::ModelExportOptions s);
  // Collects a finished export (GL thread, once a frame).
  void poll_export();

  // Crash recovery (recovery.cpp): the session state (parameters, frame,
  // LOD, view, the mask under edit) is autosaved, at most once a second
  // after a change, to pipeline::recovery_file(); a clean exit removes it. Landmark
  // edits need none: they go straight to the tracks file.
  nlohmann::json autosaved;  // the state last written
  std::chrono::steady_clock::time_point last_autosave{};
  struct Recovery {
    bool offered = false;  // the modal is up
    std::string what;      // what the file holds, for the modal
    nlohmann::json state;
  } recovery;
  bool recovered = false;
  bool autosave_failed = false;  // the autosave is off for the session (reported once)
  // Marks the mask edited (autosave soon).
  void touch() { ++mask.version; }
  // The session state the recovery file holds.
  nlohmann::json session_state() const;
  // Writes the recovery file when the session changed (rate-limited), on the GL thread.
  void autosave(bool force = false);
  // After a model is shown: offers (or, per --recover, applies or drops) a recovery file
  // newer than the model.
  void check_recovery();
  void apply_recovery();
  void discard_recovery();
  // Removes the recovery file (clean exit).
  void clean_exit();

  // Work in the background, and errors for the modal.
  std::unique_ptr<LoadJob> job;
  std::vector<std::string> errors;

  // Timing (the Plots window's frame time, --stats).
  struct Timing {
    std::vector<float> frame_ms;  // ring of recent frame times
    size_t frame_ms_next = 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double first_frame_s = -1.0;  // start to the first face on screen
    // The process's age at start (exec, re-exec, loading the libraries).
    double process_age_s = 0.0;
    double load_s = -1.0;       // start to the model uploaded (the mean, when read in steps)
    double all_modes_s = -1.0;  // start to every mode layer uploaded
    // Start-up phases (seconds since start, in order), for --stats.
    std::vector<std::pair<std::string, double>> startup;
    double since_start() const {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    void mark(const std::string& what) { startup.emplace_back(what, since_start()); }
    std::vector<float> loop_ms;  // whole frames (UI, 3D view, ImGui drawing, finished), in order,
                                 // once the model is shown and settled (as --frames counts)
    int animation_step = 0;      // --sweep-mode / --orbit frames so far
  } timing;

  // --- session.cpp
  // Starts loading or building `input` (empty: the demo) in the background.
  void open(const std::filesystem::path& input);
  // Builds the open model again from its scan folder (after landmark edits).
  void rebuild();
  // What the worker of open() and rebuild() does before it loads the model.
  enum class Prepare {
    Nothing,  // the model folder is there
    Demo,     // pipeline::prepare_demo: the demo's capture and model, as needed
    Build,    // build the model from scan_dir, with `tracks` (or tracking, saving them beside the
              // model)
  };
  void start(const std::string& title, const std::filesystem::path& model_dir,
             const std::filesystem::path& scan_dir, const std::filesystem::path& tracks,
             Prepare prepare);
  // Polls the job; uploads its result. Advances playback. Call once a frame.
  void tick(double dt);
  // Uploads a loaded model (GL thread).
  void upload(LoadedModel m);
  // The job's preview and mode layers (a model read in steps), within a
  // time budget a frame; then its result (GL thread).
  void poll_job();
  // Mode layers still to come (the sliders of modes not in are disabled).
  bool modes_loading() const { return renderer && renderer->modes_ready() < renderer->num_modes(); }
  bool model_complete() const { return loaded && loaded->complete; }
  void set_params(const std::vector<float>& p);
  void reset_params();
  void random_params(unsigned seed);
  void show_frame(int f);
  // The grid at level L, built on first use.
  const engine::GridData& grid(int level);
  void apply_lod();
  glm::mat4 pose_matrix() const;
  // Frames the face in the 3D view (its half in the split view).
  void frame_camera();
  // The training frame the scan view shows (the shown frame, or the last one).
  int scan_frame() const;
  // Starts reading the scan frame when it changed; uploads a finished read (GL thread).
  void update_scan_side();
  // Frame coordinates of training frame f to the world the face is drawn in.
  glm::mat4 scan_matrix(int f) const;
  // Work that a batch run (--screenshot) waits for before counting frames.
  bool settling() const {
    return scan.pending.valid() || exporting.job != nullptr || modes_loading() ||
           (loaded && !loaded->complete) || (controls.wanted && !controls.controls && controls.job);
  }
  int num_modes() const { return loaded ? static_cast<int>(loaded->face.sd.size()) : 0; }
  void report(const std::string& error) { errors.push_back(error); }
};

// The session's work that is not a member (one file each, in app/session/).
// timeline.cpp: the authored animation's autosave, MODEL_DIR.keys.json beside the model folder.
std::filesystem::path keys_autosave_path(const std::filesystem::path& model_dir);
// plots.cpp: the round-trip error histogram's range (px: twice the
// threshold, widened to the largest error up to four times it) and counts
// in `bins` equal bins over it (errors beyond it in the last).
inline constexpr int kRoundTripBins = 24;
float round_trip_range(const std::vector<float>& errors, float threshold);
std::vector<int> round_trip_histogram(const std::vector<float>& errors, float threshold, int bins);
// recovery.cpp: whether this run autosaves edits (windowed runs; batch runs only
// with the autosave test hook): one rule for the mask, tracks and keys autosaves.
bool autosaves(const Session& app);
// script.cpp: the scripted actions (the test hooks), once the model is shown
// (drags, views, exports), and each frame's --sweep-mode / --orbit step.
void run_script(Session& app);
// script.cpp: what is on screen as JSON (--stats): triangles, LOD, frame,
// parameters, frame times, start-to-first-frame.
void write_stats(const Session& app, const std::filesystem::path& path, int width, int height);
// draw.cpp: clears the target framebuffer (fb_width x fb_height) and draws the
// 3D view (the face, the scan beside it) into app.viewport, which the GUI's
// layout sets.
void viewport_draw(Session& app, int fb_width, int fb_height);

}  // namespace hf::gui
