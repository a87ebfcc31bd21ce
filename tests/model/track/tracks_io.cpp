#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "model/core/error.h"
#include "model/track/tracks.h"

using namespace hf::track;

namespace {

Tracks sample_tracks() {
  Tracks t;
  t.num_frames = 3;
  t.image_width = 64;
  t.image_height = 48;
  t.params = {11, 5, 2, UpdatePolicy::Previous};
  t.max_round_trip_error = 0.75f;
  Track h;
  h.name = "mouth_left";
  h.kind = LandmarkKind::Hand;
  h.px = {{10.5f, 20.25f}, {11.0f, 20.5f}, {11.75f, 21.0f}};
  h.confidence = {1.0f, 0.9f, 0.5f};
  h.weak_frames = {2};
  h.locks = {1};
  h.round_trip_error = 0.125f;
  h.fb_error = 0.25f;
  h.warp_error = 0.375f;
  h.error = 0.375f;
  Track a = h;
  a.name = "a0000";
  a.kind = LandmarkKind::Auto;
  a.status = TrackStatus::Rejected;
  a.weak_frames = {};
  a.locks = {};
  a.slip_error = 1.625f;
  a.error = 1.625f;
  t.tracks = {h, a};
  return t;
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("tracks file: writes and reads back every field", "[track][tracks_io]") {
  Tracks t = sample_tracks();
  Tracks r = parse_tracks_json(tracks_to_json(t), "t.json");
  CHECK(r.num_frames == 3);
  CHECK(r.image_width == 64);
  CHECK(r.image_height == 48);
  CHECK(r.params == t.params);
  CHECK(r.max_round_trip_error == Approx(0.75));
  REQUIRE(r.tracks.size() == 2);
  for (size_t i = 0; i < 2; ++i) {
    CHECK(r.tracks[i].name == t.tracks[i].name);
    CHECK(r.tracks[i].kind == t.tracks[i].kind);
    CHECK(r.tracks[i].status == t.tracks[i].status);
    CHECK(r.tracks[i].locks == t.tracks[i].locks);
    CHECK(r.tracks[i].weak_frames == t.tracks[i].weak_frames);
    CHECK(r.tracks[i].round_trip_error == Approx(t.tracks[i].round_trip_error));
    CHECK(r.tracks[i].fb_error == Approx(t.tracks[i].fb_error));
    CHECK(r.tracks[i].warp_error == Approx(t.tracks[i].warp_error));
    CHECK(r.tracks[i].scale_error == 0.0f);
    CHECK(r.tracks[i].slip_error == Approx(t.tracks[i].slip_error));
    CHECK(r.tracks[i].error == Approx(t.tracks[i].error));
    for (int f = 0; f < 3; ++f) {
      CHECK((r.tracks[i].px[f] - t.tracks[i].px[f]).norm() < 1e-3);
      CHECK(r.tracks[i].confidence[f] == Approx(t.tracks[i].confidence[f]).margin(1e-3));
    }
  }
  CHECK(r.find("a0000") == 1);
  CHECK(r.find("nope") == -1);
  CHECK(r.tracks[0].locked(1));
  CHECK_FALSE(r.tracks[0].locked(0));
  CHECK(r.candidate_errors.empty());  // not recorded: not written
  // The candidates' error distribution, when recorded.
  t.candidate_errors = {0.25f, 3.5f, 0.125f};
  const std::string text = tracks_to_json(t);
  CHECK(text.find("candidate_errors") != std::string::npos);
  r = parse_tracks_json(text, "t.json");
  CHECK(r.candidate_errors == std::vector<float>{0.25f, 3.5f, 0.125f});
  nlohmann::json j = nlohmann::json::parse(text);
  j["tracker"]["candidate_errors"][1] = -1;
  CHECK_THROWS_WITH(parse_tracks_json(j.dump(), "t.json"),
                    Catch::Contains("tracker.candidate_errors[1]"));
}

TEST_CASE("tracks file: rejects malformed files with the key path", "[track][tracks_io]") {
  const std::string good = tracks_to_json(sample_tracks());
  nlohmann::json j = nlohmann::json::parse(good);
  auto fails_with = [](const std::string& text, const std::string& needle) {
    INFO(needle);
    try {
      parse_tracks_json(text, "bad.json");
      FAIL("accepted a malformed file");
    } catch (const hf::Error& e) {
      std::string m = e.what();
      CHECK(m.find("bad.json") != std::string::npos);
      CHECK(m.find(needle) != std::string::npos);
    }
  };
  fails_with("{", "not valid JSON");
  fails_with("[]", "expected an object");
  {
    auto k = j;
    k.erase("frames");
    fails_with(k.dump(), "missing key \"frames\"");
  }
  {
    auto k = j;
    k["version"] = 2;
    fails_with(k.dump(), "version 2 is not supported");
  }
  {
    auto k = j;
    k["format"] = "other";
    fails_with(k.dump(), "format");
  }
  {
    auto k = j;
    k["extra"] = 1;
    fails_with(k.dump(), "unknown key \"extra\"");
  }
  {
    auto k = j;
    k["landmarks"][1]["slip_error"] = -0.5;
    fails_with(k.dump(), "errors must not be negative");
  }
  {
    auto k = j;
    k["landmarks"][0]["px"].erase(0);
    fails_with(k.dump(), "landmarks[0] \"mouth_left\".px: has 2 entries, expected 3");
  }
  {
    auto k = j;
    k["landmarks"][1]["name"] = "mouth_left";
    fails_with(k.dump(), "duplicate name");
  }
  {
    auto k = j;
    k["landmarks"][0]["locks"] = {2, 1};
    fails_with(k.dump(), "sorted and unique");
  }
  {
    auto k = j;
    k["landmarks"][0]["locks"] = {3};
    fails_with(k.dump(), "out of range");
  }
  {
    auto k = j;
    k["landmarks"][0]["kind"] = "robot";
    fails_with(k.dump(), "\"robot\" is not one of hand, auto");
  }
  {
    auto k = j;
    k["landmarks"][0]["px"][1] = {1.0, "x"};
    fails_with(k.dump(), "px[1]: expected a number");
  }
  {
    auto k = j;
    k["tracker"]["template_size"] = 12;
    fails_with(k.dump(), "must be odd");
  }
  {
    auto k = j;
    k["tracker"]["update"] = "sometimes";
    fails_with(k.dump(), "is not one of fixed, previous, anchored");
  }
  fails_with(replace_once(good, "\"confidence\": [", "\"confidence\": [7,"), "confidence");
  // Optional keys may be left out.
  auto k = j;
  k["landmarks"][0].erase("locks");
  k["landmarks"][0].erase("weak_frames");
  Tracks r = parse_tracks_json(k.dump(), "ok.json");
  CHECK(r.tracks[0].locks.empty());
}

TEST_CASE(
    "tracks file: reads files from before the warp check (scale_error, no warp_error or error)",
    "[track][tracks_io]") {
  nlohmann::json j = nlohmann::json::parse(tracks_to_json(sample_tracks()));
  for (auto& l : j["landmarks"]) {
    l.erase("warp_error");
    l.erase("error");
    l["scale_error"] = 0.5;
  }
  Tracks r = parse_tracks_json(j.dump(), "old.json");
  REQUIRE(r.tracks.size() == 2);
  CHECK(r.tracks[0].warp_error == 0.0f);
  CHECK(r.tracks[0].scale_error == Approx(0.5));
  CHECK(r.tracks[0].error == Approx(0.5));  // max(fb_error 0.25, scale_error 0.5)
  // Re-saved, the old check stays with the track.
  Tracks again = parse_tracks_json(tracks_to_json(r), "again.json");
  CHECK(again.tracks[1].scale_error == Approx(0.5));
  CHECK(again.tracks[1].error == Approx(0.5));
  // A current file's error is what it says; without it, max(fb_error, warp_error).
  nlohmann::json k = nlohmann::json::parse(tracks_to_json(sample_tracks()));
  k["landmarks"][0].erase("error");
  k["landmarks"][0]["warp_error"] = 0.625;
  CHECK(parse_tracks_json(k.dump(), "new.json").tracks[0].error == Approx(0.625));
}
