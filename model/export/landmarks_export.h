#pragma once
// The tracked landmarks as files other tools read (issue 7): per frame, an
// iBUG .pts (positions only, in track order) and a landmarks.json-style file
// (names and positions), both in texture pixels, origin top-left, y down.
#include <filesystem>
#include <string>
#include <vector>

#include "model/core/progress.h"
#include "model/track/tracks.h"

namespace hf::exports {

enum class LandmarkFormat { Pts, Json, Both };

struct LandmarkExportOptions {
  LandmarkFormat format = LandmarkFormat::Both;
  bool include_rejected = false;  // also the tracks the tracker rejected
  std::string prefix = "frame_";  // files are PREFIX0000.pts, PREFIX0000.json, ...
};

struct LandmarkExportReport {
  int frames = 0;
  int landmarks = 0;  // per frame
  std::vector<std::filesystem::path> files;
};

// Writes one file per frame and format into `dir` (created; files written
// atomically). Landmark order: the tracks' order, rejected ones skipped
// unless asked for. Throws hf::Error when no landmark is left to write.
LandmarkExportReport export_landmarks(const track::Tracks& tracks, const std::filesystem::path& dir,
                                      const LandmarkExportOptions& options = {},
                                      const Progress& progress = no_progress());

}  // namespace hf::exports
