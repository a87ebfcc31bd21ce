#pragma once
// Landmark tracks: every landmark's position in every frame of a sequence,
// on the frames' textures, as the paper's first stage produces them.
//
// Units and conventions: texture pixels, origin at the top-left corner, x to
// the right, y down (the same convention as landmarks.json and
// ground_truth/points.json).
//
// Tracks file (JSON; also documented in docs/tracks-format.md):
//   {
//     "format": "heightface-tracks",          required, exactly this string
//     "version": 1,                           required, this reader reads 1
//     "frames": 60,                           number of frames N >= 1
//     "image_size": [512, 512],               texture width, height in pixels (> 0)
//     "tracker": {                            the parameters the tracks were made with
//       "template_size": 15,                  odd, pixels at every pyramid level
//       "search_radius": 4,                   pixels at the coarsest level
//       "levels": 3,                          pyramid levels >= 1
//       "update": "anchored",                 "fixed" | "previous" | "anchored"
//       "max_round_trip_error": 1.0           rejection threshold, pixels
//     },
//     "landmarks": [
//       {
//         "name": "mouth_left",               unique, non-empty
//         "kind": "hand",                     "hand" (placed by a person) | "auto" (seeded)
//         "status": "kept",                   "kept" | "rejected" (round trip too large)
//         "round_trip_error": 0.21,           px: |start - end| after frames 0..N-1..0
//         "fb_error": 0.35,                   px: max over frames |forward - backward|
//         "warp_error": 0.4,                  px: max over frames |affine-refined - NCC match|
//         (optional, 0) "slip_error": 0.3,    px: max over frames |its acceleration - its skin's|
//         (optional, 0) "scale_error": 0.4,   px: older files' half-size template check
//         (optional) "error": 0.4,           px: what rejects: max(fb_error, warp_error,
//                                             slip weight * slip_error); when absent, the
//                                             max of the fb, warp and scale errors
//         "px": [[x, y], ...],                N positions, pixels
//         "confidence": [1.0, 0.93, ...],     N values in [-1, 1]: NCC of the match
//         "weak_frames": [31, 32],            sorted frames whose match is weak (look at them)
//         "locks": [20]                       sorted frames a person set by hand
//       }, ...
//     ]
//   }
// Every key is required except "weak_frames" and "locks" (default empty);
// unknown keys are errors (a typo must not pass silently).
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hf::track {

enum class LandmarkKind { Auto, Hand };
enum class TrackStatus { Kept, Rejected };

// How the NCC tracker's template evolves along a pass.
enum class UpdatePolicy {
  Fixed,     // always the pass's first frame's patch: no drift, but blind to deformation
  Previous,  // the previous frame's patch: follows deformation, drifts
  Anchored,  // the previous frame's patch, then re-registered against the first
             // frame's patch and corrected to it when they agree (Matthews et al.
             // 2004, "The template update problem"): follows deformation, drift-corrected
};

struct TrackerParams {
  int template_size = 15;  // odd side of the square template, pixels at every level
  int search_radius = 4;   // integer search radius at the coarsest level, pixels of that level
  int levels = 3;          // pyramid levels (1 = full resolution only)
  UpdatePolicy update = UpdatePolicy::Anchored;

  bool operator==(const TrackerParams&) const = default;
};

struct Track {
  std::string name;
  LandmarkKind kind = LandmarkKind::Auto;
  TrackStatus status = TrackStatus::Kept;
  std::vector<Eigen::Vector2f> px;  // #frames positions, texture pixels
  std::vector<float> confidence;    // #frames NCC of the match in [-1, 1] (frame 0: 1)
  std::vector<int> weak_frames;     // sorted frames where the match is weak
  std::vector<int> locks;           // sorted frames whose position a person set
  float round_trip_error = 0.0f;    // px, distance at frame 0 after the full round trip
  float fb_error = 0.0f;            // px, max over frames of |forward - backward|
  float warp_error =
      0.0f;  // px, max over frames of how far the affine refinement moved the NCC match
  float scale_error =
      0.0f;  // px, files written before the warp check: half-size template check (read, kept)
  // px, max over frames of how far p(f+1) - 2 p(f) + p(f-1) departs from the
  // same of the skin around it (its neighbours' median) beyond twice their
  // spread: about twice a one-frame slip (track.cpp, reject_slips)
  float slip_error = 0.0f;
  float error = 0.0f;  // px, max(fb_error, warp_error, slip weight * slip_error): what rejects

  bool locked(int frame) const;
  // Lists `frame` among the weak frames (kept sorted; no duplicate).
  void mark_weak(int frame);
  // A border landmark (TrackOptions::border_px; named "border_NNN"): never
  // matched, it moves with its neighbours and is weak in every frame but 0.
  bool border() const { return kind == LandmarkKind::Auto && name.rfind("border_", 0) == 0; }
};

struct Tracks {
  int num_frames = 0;
  int image_width = 0, image_height = 0;
  TrackerParams params;
  float max_round_trip_error = 1.0f;  // px, the rejection threshold used
  // The rejecting error (px) of every automatic candidate the tracker ran,
  // kept or rejected, in seeding order (tracker.candidate_errors): the
  // distribution the threshold cut, for the GUI's histogram. Empty in files
  // that do not record it.
  std::vector<float> candidate_errors;
  std::vector<Track> tracks;

  // Index of the landmark called `name`, or -1.
  int find(std::string_view name) const;
};

const char* to_string(LandmarkKind k);
const char* to_string(TrackStatus s);
const char* to_string(UpdatePolicy p);

// Serialises to the tracks file format above (pretty-printed JSON).
std::string tracks_to_json(const Tracks& tracks);
// Parses a tracks file. Strict: throws hf::Error naming `name`, the key path
// (e.g. landmarks[3] "p12" .px[7]) and what is wrong, for malformed JSON,
// missing or unknown keys, wrong types, non-finite numbers, arrays whose
// length is not the frame count, duplicate names, and locks or weak frames
// out of range or unsorted.
Tracks parse_tracks_json(std::string_view text, const std::filesystem::path& name);
// read_file + parse_tracks_json.
Tracks read_tracks(const std::filesystem::path& path);
// Writes the tracks file atomically (hf::write_file_atomic).
void write_tracks(const std::filesystem::path& path, const Tracks& tracks);

}  // namespace hf::track
