#pragma once
// The GUI and session tests' capture: a small scan folder with its model
// built once per test process (synthetic, 6 frames, R = 64).
#include <filesystem>

#include "model/pipeline/build.h"
#include "model/synth/synth.h"
#include "tests/helpers.h"

namespace hf::test::gui {

namespace fs = std::filesystem;

// scan/ (6 frames) with scan/.heightface/model and scan/.heightface/tracks.json,
// where the GUI looks for them when given the scan folder. Shared: read only.
inline const fs::path& small_scan() {
  static const TempDir dir("gui_scan");
  static const fs::path scan = [] {
    const fs::path s = dir / "scan";
    synth::Options so;
    so.frames = 6;
    so.texture_size = 256;
    so.vertices = 8000;
    so.seed = 1;
    synth::generate(s, so);
    pipeline::BuildOptions bo;
    bo.save_tracks = s / ".heightface" / "tracks.json";
    bo.topology.image_size = 64;
    pipeline::build_model(s, s / ".heightface" / "model", bo);
    return s;
  }();
  return scan;
}

// A copy of small_scan() in `work`/scan that a test may edit (its tracks
// file is SCAN/.heightface/tracks.json).
inline fs::path copy_small_scan(const fs::path& work) {
  const fs::path scan = work / "scan";
  fs::copy(small_scan(), scan, fs::copy_options::recursive);
  return scan;
}

}  // namespace hf::test::gui
