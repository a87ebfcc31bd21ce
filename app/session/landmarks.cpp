// The landmark editor's work: open the scan's textures and tracks, drop a
// landmark (locked; the frames around re-tracked), save atomically to the
// tracks file, and the bare-area overlay (the window: app/gui/panel_landmarks.cpp).
#include <cstdio>

#include "app/session/session.h"
#include "engine/gl/gl.h"
#include "model/core/error.h"
#include "model/geom/mask.h"
#include "model/track/coverage.h"
#include "model/track/seed.h"
#include "model/track/track.h"

namespace hf::gui {

namespace fs = std::filesystem;

void open_landmark_editor(Session& app) {
  LandmarkEditor& e = app.landmarks;
  const fs::path tracks = app.loaded->tracks;
  if (app.loaded->scan_dir.empty() || tracks.empty() || !fs::exists(tracks))
    throw Error(
        "no tracks for this model (" + app.loaded->model_dir.string() +
        " records none and has no tracks.json beside it): the landmark editor works on models "
        "built from a scan folder; rebuild it with heightface-cli build");
  e.folder = std::make_unique<ScanFolder>(app.loaded->scan_dir);
  e.input = std::make_unique<track::ScanTrackingInput>(track::read_for_tracking(*e.folder));
  e.editor = std::make_unique<track::TrackEditor>(track::read_tracks(tracks), e.input->sequence);
  e.tracks_file = tracks;
  e.mask = e.folder->has_mask() ? e.folder->read_mask() : cv::Mat();
  e.frame = std::max(app.frame, 0);
  e.texture_frame = -1;
  e.folds_edits = -1;
  e.status = "loaded " + tracks.filename().string();
}

void update_texture_folds(Session& app) {
  LandmarkEditor& e = app.landmarks;
  if (!e.editor || !app.loaded || e.folds_edits == e.edits) return;
  e.folds_edits = e.edits;
  e.folds = {};
  e.folds_note.clear();
  try {
    e.folds = pipeline::texture_folds(e.editor->tracks(), app.loaded->model->topology,
                                      app.loaded->model->landmark_names);
  } catch (const Error& ex) {
    e.folds_note = ex.what();
  }
}

bool landmark_drop(Session& app, int i, const Eigen::Vector2f& pos) {
  LandmarkEditor& e = app.landmarks;
  if (!e.editor) throw Error("the landmark editor is not open");
  const auto& tracks = e.editor->tracks();
  if (i < 0 || i >= static_cast<int>(tracks.tracks.size()))
    throw Error("no landmark " + std::to_string(i));
  if (e.frame < 0 || e.frame >= tracks.num_frames)
    throw Error("no frame " + std::to_string(e.frame) + " in the tracks");
  if ((pos - tracks.tracks[i].px[e.frame]).norm() <= 0.25f) return false;
  e.editor->set_landmark(i, e.frame, pos);  // locks and re-tracks
  save_landmarks(app);
  return true;
}

void save_landmarks(Session& app) {
  LandmarkEditor& e = app.landmarks;
  track::write_tracks(e.tracks_file, e.editor->tracks());
  app.set_round_trip(e.editor->tracks(), e.tracks_file.string());
  ++e.edits;
  e.status = "saved (" + std::to_string(e.edits) + " edits); rebuild to use them";
}

// The bare-area overlay of the shown frame: red where no landmark kept in
// this frame lies within the coverage reach, orange where only weak ones do.
void update_coverage(LandmarkEditor& e, const cv::Mat& texture_bgr) {
  if (e.coverage_frame == e.frame && e.coverage_edits == e.edits && e.coverage_texture) return;
  const track::Tracks& tracks = e.editor->tracks();
  const cv::Mat region = track::patch_region(geom::face_region(texture_bgr), e.mask,
                                             track::patch_margin(tracks.params));
  const float reach = track::coverage_reach(track::TrackOptions{}.coverage_px, tracks.image_width);
  const track::CoverageMap m = track::coverage_map(tracks, e.frame, region, reach);
  cv::Mat rgba(m.cover.size(), CV_8UC4, cv::Scalar(0, 0, 0, 0));
  rgba.setTo(cv::Scalar(255, 40, 40, 120), m.cover == static_cast<int>(track::Cover::Bare));
  rgba.setTo(cv::Scalar(255, 170, 0, 100), m.cover == static_cast<int>(track::Cover::WeakOnly));
  if (!e.coverage_texture || e.coverage_texture->width() != rgba.cols ||
      e.coverage_texture->height() != rgba.rows)
    e.coverage_texture =
        std::make_unique<engine::Texture>(engine::Texture::make_2d(rgba.cols, rgba.rows, GL_RGBA8));
  e.coverage_texture->upload(rgba);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "bare (red): %.1f %% of the face region farther than %.0f px from a sure "
                "landmark; weak only (orange): %.1f %%; farthest %.0f px",
                100.0 * m.bare_share, reach, 100.0 * m.weak_share, m.farthest_px);
  e.coverage_text = buf;
  e.coverage_frame = e.frame;
  e.coverage_edits = e.edits;
}

}  // namespace hf::gui
