#include "model/export/landmarks_export.h"

#include <cstdio>

#include "model/core/error.h"
#include "model/scan/landmarks.h"

namespace hf::exports {

LandmarkExportReport export_landmarks(const track::Tracks& tracks, const std::filesystem::path& dir,
                                      const LandmarkExportOptions& o, const Progress& progress) {
  std::vector<const track::Track*> kept;
  for (const auto& t : tracks.tracks)
    if (o.include_rejected || t.status == track::TrackStatus::Kept) kept.push_back(&t);
  if (kept.empty())
    throw Error(
        "landmark export: every track was rejected; nothing to write (pass --include-rejected to "
        "write them anyway)");
  for (const auto* t : kept)
    if (static_cast<int>(t->px.size()) != tracks.num_frames)
      throw Error("landmark export: track '" + t->name + "' has " + std::to_string(t->px.size()) +
                  " positions for " + std::to_string(tracks.num_frames) + " frames");
  LandmarkExportReport r;
  r.landmarks = static_cast<int>(kept.size());
  for (int f = 0; f < tracks.num_frames; ++f) {
    LandmarkSet set;
    set.image_width = tracks.image_width;
    set.image_height = tracks.image_height;
    for (const auto* t : kept) set.landmarks.push_back({t->name, t->px[f]});
    char stem[32];
    std::snprintf(stem, sizeof stem, "%04d", f);
    const std::filesystem::path base = dir / (o.prefix + stem);
    if (o.format != LandmarkFormat::Json) {
      write_pts(base.string() + ".pts", set);
      r.files.push_back(base.string() + ".pts");
    }
    if (o.format != LandmarkFormat::Pts) {
      write_landmarks_json(base.string() + ".json", set);
      r.files.push_back(base.string() + ".json");
    }
    ++r.frames;
    progress.step("writing landmarks", static_cast<double>(f + 1) / tracks.num_frames);
  }
  return r;
}

}  // namespace hf::exports
