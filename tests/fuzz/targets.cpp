// The readers behind every fuzz target (see targets.h).
#include "tests/fuzz/targets.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "model/anim/keys.h"
#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/gltf/gltf_io.h"
#include "model/gltf/param_track.h"
#include "model/ingest/cameras.h"
#include "model/pca/build.h"
#include "model/pca/local_controls.h"
#include "model/pca/masked_fill.h"
#include "model/pca/model_io.h"
#include "model/scan/landmarks.h"
#include "model/scan/mesh_io.h"
#include "model/scan/scan_folder.h"
#include "model/track/tracks.h"
#include "tests/model/pca/fixtures.h"

namespace hf::fuzz {

namespace {

void promise(bool ok, const char* what) {
  if (!ok) throw FuzzFailure(what);
}

// What every mesh reader promises about a mesh it returns.
void check_mesh(const Mesh& m) {
  promise(m.FUV.rows() == 0 || m.FUV.rows() == m.F.rows(), "FUV has another row count than F");
  promise(!m.F.size() || (m.F.minCoeff() >= 0 && m.F.maxCoeff() < m.V.rows()),
          "a face index is out of range");
  promise(!m.FUV.size() || (m.FUV.minCoeff() >= 0 && m.FUV.maxCoeff() < m.UV.rows()),
          "a UV index is out of range");
  promise(m.V.allFinite() && m.UV.allFinite(), "a vertex or UV is not finite");
}

}  // namespace

void obj(std::string_view bytes) { check_mesh(parse_obj(bytes, "fuzz.obj").mesh); }

void ply(std::string_view bytes) { check_mesh(parse_ply(bytes, "fuzz.ply")); }

void landmarks_json(std::string_view bytes) { parse_landmarks_json(bytes, "landmarks.json"); }

void pts(std::string_view bytes) { parse_pts(bytes, "landmarks.pts"); }

void sequence_json(std::string_view bytes) { parse_sequence_json(bytes, "sequence.json"); }

void model_json(std::string_view bytes) {
  const pca::ModelHeader h = pca::parse_model_json(bytes, "fuzz/model.json");
  promise(static_cast<int>(h.mode_texture.size()) == h.model.num_modes() &&
              static_cast<int>(h.mode_height.size()) == h.model.num_modes(),
          "model.json: image lists disagree with the mode count");
}

// The tracks file is also the project file (landmark edits and locks live in
// it): what it parses to must survive writing and reading back.
void tracks_json(std::string_view bytes) {
  const track::Tracks t = track::parse_tracks_json(bytes, "tracks.json");
  const track::Tracks back = track::parse_tracks_json(track::tracks_to_json(t), "again.json");
  promise(back.tracks.size() == t.tracks.size() && back.num_frames == t.num_frames,
          "tracks: round trip changed sizes");
  for (size_t i = 0; i < t.tracks.size(); ++i)
    promise(back.tracks[i].name == t.tracks[i].name && back.tracks[i].locks == t.tracks[i].locks,
            "tracks: round trip changed a name or locks");
}

void gltf_import(std::string_view bytes) {
  const gltf::Asset a = gltf::parse_gltf(bytes, "fuzz.glb");
  // Touch what was decoded, so a bad size shows up under ASan.
  volatile float sink = 0;
  if (a.mesh.num_vertices() > 0) sink = sink + a.mesh.positions(a.mesh.num_vertices() - 1, 2);
  for (const auto& t : a.mesh.targets)
    if (t.d_position.rows() > 0) sink = sink + t.d_position(t.d_position.rows() - 1, 0);
  (void)sink;
}

// A camera rig's cameras.json (ingest of camera folders).
void cameras_json(std::string_view bytes) {
  for (const auto& c : ingest::parse_cameras_json(bytes, "cameras.json"))
    promise(c.image_size.width > 0 && c.image_size.height > 0 && c.K.allFinite(),
            "cameras: a bad camera was accepted");
}

// The parameter track that drives an export (heightface-params): what it
// parses to must survive writing and reading back.
void param_track(std::string_view bytes) {
  const gltf::ParamTrack t = gltf::parse_param_track(bytes, "params.json");
  promise(t.params.rows() == t.num_frames(), "params: a row per frame");
  // A pose's translation and scale are optional (a rotation alone is a pose).
  promise(
      !t.has_pose() || (static_cast<int>(t.rotation.size()) == t.num_frames() &&
                        (t.translation.rows() == 0 || t.translation.rows() == t.num_frames()) &&
                        (t.scale.empty() || static_cast<int>(t.scale.size()) == t.num_frames())),
      "params: a pose per frame");
  const gltf::ParamTrack back = gltf::parse_param_track(gltf::param_track_to_json(t), "again.json");
  promise(back.num_frames() == t.num_frames() && back.params.cols() == t.params.cols(),
          "params: round trip changed sizes");
}

void keys_json(std::string_view bytes) {
  const anim::Animation a = anim::parse_keys(bytes, "keys.json");
  for (const anim::Curve& c : a.curves) {
    promise(!c.keys.empty(), "keys: a curve without keys");
    double lo = c.keys[0].v, hi = lo;
    for (const anim::Key& k : c.keys) lo = std::min(lo, k.v), hi = std::max(hi, k.v);
    for (double t :
         {-1.0, c.keys[0].t, 0.5 * (c.keys[0].t + c.keys.back().t), c.keys.back().t + 1}) {
      const double v = anim::evaluate(c, t);
      promise(v >= lo && v <= hi, "keys: a curve left the range of its keys");
    }
  }
  // Sampling is duration * fps: only where that stays small. Control curves
  // through three controls (a fixed rotation) when they fit them.
  static const pca::LocalControls controls = [] {
    pca::LocalControls c;
    c.rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.6, 0.0, 0.8)).toRotationMatrix();
    for (const char* n : {"jaw", "lips", "brows"}) c.controls.emplace_back().name = n;
    return c;
  }();
  const bool fits = !anim::has_controls(a) || (anim::controls_used(a) <= 3 && [&] {
    try {
      anim::check_controls(a, controls, "keys.json");
      return true;
    } catch (const Error&) {
      return false;
    }
  }());
  if (a.duration() * a.fps < 1e5 && fits) {
    const gltf::ParamTrack t = anim::sample_track(a, 3, &controls);
    promise(t.num_frames() == anim::sample_count(a), "keys: sample count");
    promise(t.params.allFinite(), "keys: a sample is not finite");
  }
  promise(anim::parse_keys(anim::keys_to_json(a), "again.json") == a,
          "keys: round trip changed it");
}

// The model folder: a small valid model (16^2, 3 modes, masked fill and Gram
// matrices) is saved once per process; an input replaces one of its files
// (the first byte picks which, in name order; the rest is the content) and
// the folder is loaded.

const ModelFolder& model_folder_fixture() {
  static const ModelFolder f = [] {
    namespace fs = std::filesystem;
    ModelFolder m;
    const fs::path root =
        fs::temp_directory_path() / ("heightface-fuzz-model-" + std::to_string(::getpid()));
    m.base = root / "base";
    m.work = root / "work";
    pca::test::SetOptions so;
    so.frames = 8;
    so.noise = 0.01;
    pca::test::SyntheticSet s = pca::test::make_set(so);
    s.mask(cv::Rect(6, 6, 3, 2)).setTo(255);  // an "inner mouth": masked texels to fill
    pca::BuildOptions o;
    o.modes = 3;
    pca::AppearanceModel model = pca::build_model(s.topology, s.mask, s.frames, o);
    model.masked_fill = pca::prepare_masked_fill(model);
    pca::save_model(m.base, model);
    for (const auto& e : fs::recursive_directory_iterator(m.base))
      if (e.is_regular_file()) m.files.push_back(fs::relative(e.path(), m.base));
    std::sort(m.files.begin(), m.files.end());
    struct RemoveAtExit {
      fs::path dir;
      ~RemoveAtExit() {
        std::error_code ec;
        fs::remove_all(dir, ec);
      }
    };
    static const RemoveAtExit cleanup{root};
    return m;
  }();
  return f;
}

void model_folder(std::string_view bytes) {
  namespace fs = std::filesystem;
  const ModelFolder& f = model_folder_fixture();
  if (bytes.empty()) return;
  const fs::path& which = f.files[static_cast<unsigned char>(bytes[0]) % f.files.size()];
  std::error_code ec;
  fs::remove_all(f.work, ec);
  fs::copy(f.base, f.work, fs::copy_options::recursive);
  write_file_atomic(f.work / which, std::string(bytes.substr(1)));
  const pca::AppearanceModel m = pca::load_model(f.work);
  const auto R = static_cast<Eigen::Index>(m.image_size());
  promise(m.mask.rows == R && m.mask.cols == R, "model folder: the mask is not R x R");
  promise(m.masked_fill.empty() || m.masked_fill.height.cols() == m.num_modes() + 1,
          "model folder: the masked fill has another mode count");
}

const std::vector<Target>& targets() {
  static const std::vector<Target> t = {
      {"obj", obj},
      {"ply", ply},
      {"landmarks_json", landmarks_json},
      {"pts", pts},
      {"sequence_json", sequence_json},
      {"model_json", model_json},
      {"tracks_json", tracks_json},
      {"gltf_import", gltf_import},
      {"model_folder", model_folder},
      {"cameras_json", cameras_json},
      {"param_track", param_track},
      {"keys_json", keys_json},
  };
  return t;
}

// One input: the reader either succeeds or throws hf::Error; a FuzzFailure
// or any other exception escapes.
void run(const std::function<void(std::string_view)>& read, std::string_view bytes) {
  try {
    read(bytes);
  } catch (const Error&) {
  }
}

}  // namespace hf::fuzz
