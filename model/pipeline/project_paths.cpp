#include "model/pipeline/project_paths.h"

#include <cstdlib>
#include <system_error>

#include "model/core/atomic_file.h"
#include "model/pca/model_io.h"
#include "model/pipeline/build.h"

namespace hf::pipeline {

namespace fs = std::filesystem;

namespace {

fs::path absolute_normal(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = p;
  a = a.lexically_normal();
  if (!a.has_filename() && a.has_parent_path() && a != a.root_path())
    a = a.parent_path();  // "x/" -> "x"
  return a;
}

bool path_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

// MODEL_DIR + suffix, beside the folder ("x/model/" names the folder "model").
fs::path sibling(const fs::path& model_dir, const std::string& suffix) {
  const fs::path m = absolute_normal(model_dir);
  return m.parent_path() / (m.filename().string() + suffix);
}

}  // namespace

bool is_model_dir(const fs::path& dir) { return path_exists(dir / "model.json"); }

fs::path default_model_dir(const fs::path& scan_dir) {
  fs::path out = scan_dir.has_filename() ? scan_dir : scan_dir.parent_path();
  out += ".model";
  return out;
}

fs::path app_model_dir(const fs::path& scan_dir) { return scan_dir / ".heightface" / "model"; }

fs::path default_cache_dir(const fs::path& model_dir) {
  fs::path out = model_dir.has_filename() ? model_dir : model_dir.parent_path();
  out += ".cache";
  return out;
}

fs::path tracks_beside(const fs::path& model_dir) {
  const fs::path m = model_dir.has_filename() ? model_dir : model_dir.parent_path();
  return m.parent_path() / "tracks.json";
}

fs::path recovery_file(const fs::path& model_dir) { return sibling(model_dir, ".recovery.json"); }
fs::path recovery_mask_file(const fs::path& model_dir) {
  return sibling(model_dir, ".recovery_mask.png");
}

std::string path_from_model(const fs::path& model_dir, const fs::path& file) {
  const fs::path m = absolute_normal(model_dir), f = absolute_normal(file);
  if (m.root_path() == f.root_path()) {
    const fs::path rel = f.lexically_relative(m);
    if (!rel.empty()) return rel.generic_string();
  }
  return f.generic_string();
}

ModelSources model_sources(const fs::path& model_dir) {
  ModelSources s;
  const fs::path m = absolute_normal(model_dir);
  const fs::path json_path = m / "model.json";
  const pca::BuildSource recorded =
      pca::parse_model_json(read_file(json_path), json_path).model.source;
  auto resolve = [&](const std::string& p) {
    if (p.empty()) return fs::path();
    const fs::path q = fs::path(p).is_absolute() ? fs::path(p) : m / p;
    return path_exists(q) ? q.lexically_normal() : fs::path();
  };
  s.scan_dir = resolve(recorded.scan_dir);
  s.tracks = resolve(recorded.tracks);
  s.recorded = !s.scan_dir.empty() || !s.tracks.empty();
  if (s.scan_dir.empty()) {
    // The layouts the app and the demo make: SCAN/.heightface/model, DIR/model beside DIR/scan.
    const fs::path parent = m.parent_path();
    for (const fs::path& c :
         {parent.filename() == ".heightface" ? parent.parent_path() : fs::path(), parent / "scan"})
      if (!c.empty() && path_exists(c / "sequence.json")) {
        s.scan_dir = c;
        break;
      }
  }
  if (s.tracks.empty() && !s.scan_dir.empty() && path_exists(tracks_beside(m)))
    s.tracks = tracks_beside(m);
  return s;
}

Demo demo_folders() {
  Demo d;
  if (const char* e = std::getenv("HEIGHTFACE_DEMO_DIR"); e && *e) {
    d.dir = e;
  } else {
    const char* home = std::getenv("HOME");
    d.dir = fs::path(home ? home : ".") / ".cache" / "heightface" / "demo";
  }
  d.scan = d.dir / "scan";
  d.model = d.dir / "model";
  d.tracks = tracks_beside(d.model);
  return d;
}

synth::Options demo_capture() {
  synth::Options o;
  o.frames = 60;
  o.texture_size = 512;
  o.seed = 1;
  return o;
}

DemoWork demo_work(const Demo& d) {
  DemoWork w;
  w.synthesise = !path_exists(d.scan / "sequence.json");
  if (w.synthesise || !is_model_dir(d.model)) {
    w.build = true;
    w.retrack = w.synthesise || !path_exists(d.tracks);
    return w;
  }
  std::error_code ec;
  const auto model_time = fs::last_write_time(d.model / "model.json", ec);
  const auto scan_time = fs::last_write_time(d.scan / "sequence.json", ec);
  if (!ec && scan_time > model_time) w.build = w.retrack = true;  // a new capture: track it afresh
  // A model from before masked_fill.bin (docs/model-format.md): rebuilt, so
  // the app opens it without preparing the substitutes.
  if (!w.build && read_file(d.model / "model.json").find("\"masked_fill\"") == std::string::npos) {
    w.build = true;
    w.retrack = !path_exists(d.tracks);
  }
  return w;
}

DemoWork prepare_demo(const Demo& d, const Progress& progress) {
  const DemoWork w = demo_work(d);
  double at = 0.0;
  if (w.synthesise) {
    synth::generate(d.scan, demo_capture(), progress.sub(0.0, 0.3));
    at = 0.3;
  }
  if (w.build) {
    BuildOptions o;
    if (w.retrack)
      o.save_tracks = d.tracks;
    else
      o.tracks_file = d.tracks;
    build_model(d.scan, d.model, o, progress.sub(at, 1.0));
  }
  progress.step("demo ready", 1.0);
  return w;
}

}  // namespace hf::pipeline
