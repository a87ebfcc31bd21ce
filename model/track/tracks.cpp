#include "model/track/tracks.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/core/json_util.h"

namespace hf::track {

using nlohmann::json;

bool Track::locked(int frame) const {
  return std::binary_search(locks.begin(), locks.end(), frame);
}

void Track::mark_weak(int frame) {
  const auto at = std::lower_bound(weak_frames.begin(), weak_frames.end(), frame);
  if (at == weak_frames.end() || *at != frame) weak_frames.insert(at, frame);
}

int Tracks::find(std::string_view name) const {
  for (size_t i = 0; i < tracks.size(); ++i)
    if (tracks[i].name == name) return static_cast<int>(i);
  return -1;
}

const char* to_string(LandmarkKind k) { return k == LandmarkKind::Hand ? "hand" : "auto"; }
const char* to_string(TrackStatus s) { return s == TrackStatus::Kept ? "kept" : "rejected"; }
const char* to_string(UpdatePolicy p) {
  switch (p) {
    case UpdatePolicy::Fixed:
      return "fixed";
    case UpdatePolicy::Previous:
      return "previous";
    case UpdatePolicy::Anchored:
      return "anchored";
  }
  return "anchored";
}

namespace {

// Rounds to 1/1000 px so files stay small and diff-able; far below tracking accuracy.
double r3(double v) { return std::round(v * 1000.0) / 1000.0; }

}  // namespace

std::string tracks_to_json(const Tracks& t) {
  json j;
  j["format"] = "heightface-tracks";
  j["version"] = 1;
  j["frames"] = t.num_frames;
  j["image_size"] = {t.image_width, t.image_height};
  j["tracker"] = {{"template_size", t.params.template_size},
                  {"search_radius", t.params.search_radius},
                  {"levels", t.params.levels},
                  {"update", to_string(t.params.update)},
                  {"max_round_trip_error", r3(t.max_round_trip_error)}};
  if (!t.candidate_errors.empty()) {
    json ce = json::array();
    for (float e : t.candidate_errors) ce.push_back(r3(e));
    j["tracker"]["candidate_errors"] = std::move(ce);
  }
  json lms = json::array();
  for (const Track& tr : t.tracks) {
    json px = json::array(), conf = json::array();
    for (const auto& p : tr.px) px.push_back({r3(p.x()), r3(p.y())});
    for (float c : tr.confidence) conf.push_back(r3(c));
    lms.push_back({{"name", tr.name},
                   {"kind", to_string(tr.kind)},
                   {"status", to_string(tr.status)},
                   {"round_trip_error", r3(tr.round_trip_error)},
                   {"fb_error", r3(tr.fb_error)},
                   {"warp_error", r3(tr.warp_error)},
                   {"slip_error", r3(tr.slip_error)},
                   {"error", r3(tr.error)},
                   {"px", px},
                   {"confidence", conf},
                   {"weak_frames", tr.weak_frames},
                   {"locks", tr.locks}});
    // Only files from before the warp check carry the scale check; keep it when re-saving them.
    if (tr.scale_error > 0) lms.back()["scale_error"] = r3(tr.scale_error);
  }
  j["landmarks"] = lms;
  return j.dump(1) + "\n";
}

namespace {

// The strict reader, plus the tracks file's sorted frame lists.
class Reader : public detail::StrictJson {
 public:
  explicit Reader(const std::filesystem::path& name)
      : StrictJson(name,
                   "write the file with heightface-cli track, or fix it by hand as "
                   "docs/tracks-format.md describes") {}

  std::vector<int> frame_list(const json& v, const std::string& where, int frames) const {
    array(v, where);
    std::vector<int> out;
    for (size_t i = 0; i < v.size(); ++i) {
      std::string w = where + "[" + std::to_string(i) + "]";
      int f = integer(v[i], w, 0, frames - 1);
      if (!out.empty() && f <= out.back()) fail(w, "frames must be sorted and unique");
      out.push_back(f);
    }
    return out;
  }
};

}  // namespace

Tracks parse_tracks_json(std::string_view text, const std::filesystem::path& name) {
  Reader r(name);
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    r.fail("", std::string("not valid JSON (") + e.what() + ")");
  }
  r.object(j, "");
  r.only_keys(j, {"format", "version", "frames", "image_size", "tracker", "landmarks"}, "");
  if (r.string(r.member(j, "format", ""), "format") != "heightface-tracks")
    r.fail("format", "expected \"heightface-tracks\"");
  int version = r.integer(r.member(j, "version", ""), "version", 0, 1000000);
  if (version != 1)
    r.fail("version",
           "version " + std::to_string(version) + " is not supported (this reader reads 1)");

  Tracks t;
  t.num_frames = r.integer(r.member(j, "frames", ""), "frames", 1, 10000000);
  const json& size = r.array(r.member(j, "image_size", ""), "image_size");
  if (size.size() != 2) r.fail("image_size", "expected [width, height]");
  t.image_width = r.integer(size[0], "image_size[0]", 1, 1 << 20);
  t.image_height = r.integer(size[1], "image_size[1]", 1, 1 << 20);

  const json& tr = r.object(r.member(j, "tracker", ""), "tracker");
  r.only_keys(tr,
              {"template_size", "search_radius", "levels", "update", "max_round_trip_error",
               "candidate_errors"},
              "tracker");
  t.params.template_size =
      r.integer(r.member(tr, "template_size", "tracker"), "tracker.template_size", 3, 1001);
  if (t.params.template_size % 2 == 0) r.fail("tracker.template_size", "must be odd");
  t.params.search_radius =
      r.integer(r.member(tr, "search_radius", "tracker"), "tracker.search_radius", 1, 1000);
  t.params.levels = r.integer(r.member(tr, "levels", "tracker"), "tracker.levels", 1, 16);
  std::string up = r.string(r.member(tr, "update", "tracker"), "tracker.update");
  if (up == "fixed")
    t.params.update = UpdatePolicy::Fixed;
  else if (up == "previous")
    t.params.update = UpdatePolicy::Previous;
  else if (up == "anchored")
    t.params.update = UpdatePolicy::Anchored;
  else
    r.fail("tracker.update", "\"" + up + "\" is not one of fixed, previous, anchored");
  t.max_round_trip_error = static_cast<float>(
      r.number(r.member(tr, "max_round_trip_error", "tracker"), "tracker.max_round_trip_error"));
  if (t.max_round_trip_error < 0) r.fail("tracker.max_round_trip_error", "must not be negative");
  if (auto ce = tr.find("candidate_errors"); ce != tr.end()) {
    const json& a = r.array(*ce, "tracker.candidate_errors");
    for (size_t i = 0; i < a.size(); ++i) {
      const std::string w = "tracker.candidate_errors[" + std::to_string(i) + "]";
      const double e = r.number(a[i], w);
      if (e < 0) r.fail(w, "must not be negative");
      t.candidate_errors.push_back(static_cast<float>(e));
    }
  }

  const json& lms = r.array(r.member(j, "landmarks", ""), "landmarks");
  std::set<std::string> names;
  const int n = t.num_frames;
  for (size_t i = 0; i < lms.size(); ++i) {
    std::string w = "landmarks[" + std::to_string(i) + "]";
    const json& l = r.object(lms[i], w);
    Track k;
    k.name = r.string(r.member(l, "name", w), w + ".name");
    if (k.name.empty()) r.fail(w + ".name", "must not be empty");
    w += " \"" + k.name + "\"";
    if (!names.insert(k.name).second) r.fail(w, "duplicate name");
    r.only_keys(l,
                {"name", "kind", "status", "round_trip_error", "fb_error", "warp_error",
                 "scale_error", "slip_error", "error", "px", "confidence", "weak_frames", "locks"},
                w);
    std::string kind = r.string(r.member(l, "kind", w), w + ".kind");
    if (kind == "hand")
      k.kind = LandmarkKind::Hand;
    else if (kind == "auto")
      k.kind = LandmarkKind::Auto;
    else
      r.fail(w + ".kind", "\"" + kind + "\" is not one of hand, auto");
    std::string status = r.string(r.member(l, "status", w), w + ".status");
    if (status == "kept")
      k.status = TrackStatus::Kept;
    else if (status == "rejected")
      k.status = TrackStatus::Rejected;
    else
      r.fail(w + ".status", "\"" + status + "\" is not one of kept, rejected");
    k.round_trip_error =
        static_cast<float>(r.number(r.member(l, "round_trip_error", w), w + ".round_trip_error"));
    k.fb_error = static_cast<float>(r.number(r.member(l, "fb_error", w), w + ".fb_error"));
    if (l.contains("scale_error"))
      k.scale_error = static_cast<float>(r.number(l["scale_error"], w + ".scale_error"));
    if (l.contains("warp_error"))
      k.warp_error = static_cast<float>(r.number(l["warp_error"], w + ".warp_error"));
    if (l.contains("slip_error"))
      k.slip_error = static_cast<float>(r.number(l["slip_error"], w + ".slip_error"));
    k.error = l.contains("error") ? static_cast<float>(r.number(l["error"], w + ".error"))
                                  : std::max({k.fb_error, k.warp_error, k.scale_error});
    if (k.round_trip_error < 0 || k.fb_error < 0 || k.warp_error < 0 || k.scale_error < 0 ||
        k.slip_error < 0 || k.error < 0)
      r.fail(w, "errors must not be negative");

    const json& px = r.array(r.member(l, "px", w), w + ".px");
    if (static_cast<int>(px.size()) != n)
      r.fail(w + ".px", "has " + std::to_string(px.size()) + " entries, expected " +
                            std::to_string(n) + " (one per frame)");
    for (int f = 0; f < n; ++f) {
      std::string wf = w + ".px[" + std::to_string(f) + "]";
      const json& p = r.array(px[f], wf);
      if (p.size() != 2) r.fail(wf, "expected [x, y]");
      k.px.emplace_back(static_cast<float>(r.number(p[0], wf)),
                        static_cast<float>(r.number(p[1], wf)));
    }
    const json& conf = r.array(r.member(l, "confidence", w), w + ".confidence");
    if (static_cast<int>(conf.size()) != n)
      r.fail(w + ".confidence", "has " + std::to_string(conf.size()) + " entries, expected " +
                                    std::to_string(n) + " (one per frame)");
    for (int f = 0; f < n; ++f) {
      std::string wf = w + ".confidence[" + std::to_string(f) + "]";
      double c = r.number(conf[f], wf);
      if (c < -1.0001 || c > 1.0001) r.fail(wf, "must lie in [-1, 1]");
      k.confidence.push_back(static_cast<float>(c));
    }
    if (l.contains("weak_frames"))
      k.weak_frames = r.frame_list(l["weak_frames"], w + ".weak_frames", n);
    if (l.contains("locks")) k.locks = r.frame_list(l["locks"], w + ".locks", n);
    t.tracks.push_back(std::move(k));
  }
  return t;
}

Tracks read_tracks(const std::filesystem::path& path) {
  return parse_tracks_json(read_file(path), path);
}

void write_tracks(const std::filesystem::path& path, const Tracks& tracks) {
  write_file_atomic(path, tracks_to_json(tracks));
}

}  // namespace hf::track
