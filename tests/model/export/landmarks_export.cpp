// Landmark export: per-frame .pts and JSON read back by the project's readers.
#include "model/export/landmarks_export.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "model/scan/landmarks.h"
#include "tests/helpers.h"

using namespace hf;

namespace {

track::Tracks three_tracks() {
  track::Tracks t;
  t.num_frames = 4;
  t.image_width = 512;
  t.image_height = 256;
  for (int i = 0; i < 3; ++i) {
    track::Track tr;
    tr.name = "p" + std::to_string(i);
    for (int f = 0; f < 4; ++f) tr.px.emplace_back(100.0f + i + 0.25f * f, 50.5f + 10 * i);
    tr.confidence.assign(4, 1.0f);
    if (i == 1) tr.status = track::TrackStatus::Rejected;
    t.tracks.push_back(tr);
  }
  return t;
}

}  // namespace

TEST_CASE("landmark export: per-frame .pts and JSON read back with the scan readers", "[export]") {
  test::TempDir dir("lm_export");
  const exports::LandmarkExportReport r = exports::export_landmarks(three_tracks(), dir.path());
  CHECK(r.frames == 4);
  CHECK(r.landmarks == 2);  // the rejected track is left out
  CHECK(r.files.size() == 8);
  const LandmarkSet pts = read_landmarks(dir / "frame_0003.pts");
  REQUIRE(pts.landmarks.size() == 2);
  CHECK(pts.landmarks[1].px.x() == Approx(102.75f));
  CHECK(pts.landmarks[1].px.y() == Approx(70.5f));
  const LandmarkSet js = read_landmarks(dir / "frame_0002.json");
  REQUIRE(js.landmarks.size() == 2);
  CHECK(js.landmarks[1].name == "p2");
  CHECK(js.image_width == 512);
  CHECK(js.image_height == 256);
  CHECK(js.landmarks[0].px.x() == Approx(100.5f));
}

TEST_CASE("landmark export: options pick the format and the rejected tracks", "[export]") {
  test::TempDir dir("lm_export");
  exports::LandmarkExportOptions o;
  o.format = exports::LandmarkFormat::Pts;
  o.include_rejected = true;
  o.prefix = "lm_";
  const auto r = exports::export_landmarks(three_tracks(), dir.path(), o);
  CHECK(r.landmarks == 3);
  CHECK(std::filesystem::exists(dir / "lm_0000.pts"));
  CHECK_FALSE(std::filesystem::exists(dir / "lm_0000.json"));
  track::Tracks none = three_tracks();
  for (auto& t : none.tracks) t.status = track::TrackStatus::Rejected;
  CHECK_THROWS_AS(exports::export_landmarks(none, dir.path()), Error);
}
