#pragma once
// The timeline's state without its drawing (the app's timeline panel draws
// it; tests drive it directly): key edits with undo and redo, the transport
// (time, play, loop, speed) and the recorder that turns live slider moves
// into keys.
#include <map>
#include <vector>

#include "model/anim/keys.h"

namespace hf::anim {

// Keys closer in time than this (seconds) are the same key.
inline constexpr double kTimeEpsilon = 1e-4;

// An animation under edit. Every edit is one undo step; an edit that changes
// nothing records none. Snapshots: an animation is small (keys, not frames).
class KeyEditor {
 public:
  explicit KeyEditor(Animation a = {}) : anim_(std::move(a)) {}
  const Animation& animation() const { return anim_; }
  // Replaces the whole animation (a file loaded): one undo step.
  void replace(Animation a);

  // Sets (adds, or replaces the value of the key within kTimeEpsilon of t) a
  // key on `target`; a new curve is cubic.
  void set_key(const Target& target, double t, double v);
  // Sets keys on many targets at one time as one undo step.
  void set_keys(const std::vector<std::pair<Target, double>>& values, double t);
  // Deletes the key at t (the curve goes with its last key). False: none there.
  bool delete_key(const Target& target, double t);
  // Moves the key at `from` to time `to` (>= 0), replacing one there. False: none at `from`.
  bool move_key(const Target& target, double from, double to);
  // Copies every curve's key at `from` to `to` (one undo step). Returns the keys copied.
  int copy_keys(double from, double to);
  void set_interpolation(const Target& target, Interpolation i);
  void set_fps(double fps);
  void set_presets(std::vector<Preset> presets);
  // Replaces the keys of `target` within [t0, t1] by `keys` (the recorder's take).
  void replace_range(const Target& target, double t0, double t1, const std::vector<Key>& keys,
                     Interpolation i);

  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  void undo();
  void redo();
  // Bumped by every change (edits, undo, redo): what the autosave watches.
  int version() const { return version_; }

 private:
  void commit(Animation next);
  Animation anim_;
  std::vector<Animation> undo_, redo_;
  int version_ = 0;
};

// The keys at times t (within kTimeEpsilon) of a curve; -1 when none.
int key_at(const Curve& c, double t);

// The playhead: time in seconds, advanced by play at `speed`, wrapping at
// `duration` with loop or stopping there without.
struct Transport {
  double time = 0.0;
  bool playing = false, loop = true;
  double speed = 1.0;
  void advance(double dt, double duration);
};

// Samples (t, v) (times increasing) reduced to keys that reproduce them
// within `tolerance` with `interpolation`: top-down refinement as in
// Ramer-Douglas-Peucker, but measured with the curve's own interpolation,
// starting from the end samples and adding the worst-fit sample until every
// sample is within tolerance. The keys are a subset of the samples.
// `around`: keys of the curve outside the samples' span that stay (they
// shape a cubic's tangents near the span's ends), measured with.
std::vector<Key> simplify(const std::vector<Key>& samples, double tolerance,
                          Interpolation interpolation, const std::vector<Key>& around = {});

// Live slider moves into keys. While recording, each frame's values of the
// targets the user moved are sampled at the playhead's time; stop() reduces
// each target's samples (simplify) and writes them into the editor, replacing
// that target's keys over the recorded span.
class Recorder {
 public:
  // The recorded keys fit the samples within this (sd for modes, degrees or
  // mm for the pose): 0.02 sd is 1/300 of a slider's +-3 sd range.
  double tolerance = 0.02;
  Interpolation interpolation = Interpolation::Cubic;

  bool recording() const { return recording_; }
  void start() {
    recording_ = true;
    samples_.clear();
  }
  // One frame: `target` is at `v` at time t. The app samples a target from
  // the frame the user first moves it to the end of the take.
  void sample(const Target& target, double t, double v);
  bool touched(const Target& target) const { return samples_.count(target) > 0; }
  // Ends the take; returns the keys written.
  int stop(KeyEditor& editor);

 private:
  bool recording_ = false;
  std::map<Target, std::vector<Key>> samples_;
};

}  // namespace hf::anim
