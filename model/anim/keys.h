#pragma once
// An authored animation: key curves on the model's modes, its local controls
// (model/pca/local_controls.h) and the head pose, what the app's timeline edits and `heightface-cli
// export --animation keys.json` reads (docs/animation.md).
//
// File format (JSON, "heightface-keys"):
//   {
//     "format": "heightface-keys",     required, exactly this string
//     "version": 1,                    required
//     "units": "sd",                   required, exactly "sd": mode values are standard
//                                      deviations of the mode (sqrt of its eigenvalue)
//     "fps": 30,                       required, > 0: the rate exports sample it at
//     "curves": [                      required (may be empty)
//       { "mode": 0,                   the target: exactly one of
//                                        "mode": I (0-based, as `heightface --mode I=V`),
//                                        "pose": "yaw"|"pitch"|"roll" (degrees,
//                                          R = Ry(yaw) Rx(pitch) Rz(roll)) or "x"|"y"|"z" (mm),
//                                        "control": I (0-based, the model's local controls
//                                          in LocalControls order; values in sd)
//         "name": "jaw",               optional, control curves only: the control's name
//                                      (Heightface writes it); read against a model it
//                                      must be that model's control I's name
//         "interpolation": "cubic",    "step" | "linear" | "cubic" (monotone cubic Hermite)
//         "keys": [[0.0, 0.0], ...] }, at least one [time s >= 0, value]; times strictly
//                                      increasing
//       ...
//     ],
//     "presets": [                     optional: named expressions to blend toward
//       { "name": "smile", "modes": [0.5, -1.2] } ]   values in sd, the first P modes
//   }
// Before its first key a curve holds its first value, after its last key its
// last value; modes, controls and pose channels without a curve stay at 0;
// the animation lasts until the last key of any curve. Two curves on one
// target are an error; so is any unknown key (messages name the key path).
//
// Controls add to the modes in sd: the face's mode values at time t are
//   mode_sd(t) = modes(t) + rotation * controls(t)
// (LocalControls::rotation, K x K), so sampling a file with control curves
// needs the model's local controls; without control curves it needs nothing.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/gltf/param_track.h"

namespace hf::pca {
struct AppearanceModel;
struct LocalControls;
}  // namespace hf::pca

namespace hf::anim {

enum class Interpolation { Step, Linear, Cubic };

// The head pose's channels: yaw, pitch, roll in degrees (R = Ry(yaw)
// Rx(pitch) Rz(roll), about the model's origin), x, y, z translation in mm.
enum class PoseChannel { Yaw, Pitch, Roll, X, Y, Z };
inline constexpr int kPoseChannels = 6;
const char* pose_channel_name(PoseChannel c);  // "yaw", .. "z"

// What a curve drives: a mode, a pose channel, or a local control (the
// column of LocalControls::rotation, in its order).
struct Target {
  enum class Kind { Mode, Pose, Control } kind = Kind::Mode;
  int index = 0;  // the mode, PoseChannel, or control
  bool operator==(const Target&) const = default;
  auto operator<=>(const Target&) const = default;
};
// "mode 1", "control 1" (1-based, as the sliders), "yaw", ..
std::string target_name(const Target& t);

struct Key {
  double t = 0.0;  // seconds
  double v = 0.0;  // sd (modes), degrees or mm (pose)
  bool operator==(const Key&) const = default;
};

struct Curve {
  Target target;
  Interpolation interpolation = Interpolation::Cubic;
  std::vector<Key> keys;  // at least one, times strictly increasing
  // Control curves: the control's name ("jaw") the keys were made for, as
  // Heightface writes it (name_controls); empty: not checked (check_controls).
  std::string name;
  bool operator==(const Curve&) const = default;
};

struct Preset {
  std::string name;
  std::vector<float> modes;  // sd, the first P modes (the rest are 0)
  bool operator==(const Preset&) const = default;
};

struct Animation {
  double fps = 30.0;
  std::vector<Curve> curves;  // at most one per target, sorted by target
  std::vector<Preset> presets;

  double duration() const;  // the last key of any curve (0 without keys)
  const Curve* find(const Target& t) const;
  Curve* find(const Target& t);
  bool operator==(const Animation&) const = default;
};

// The curve's value at time t. Cubic is the monotone cubic Hermite of
// Fritsch and Carlson (SIAM J. Numer. Anal. 17(2), 1980): it passes through
// every key and, between two keys, stays within their values (no overshoot).
// Precondition: at least one key.
double evaluate(const Curve& curve, double t);

// The whole animation at time t. `modes`: the mode curves' values in sd
// (modes without a curve 0), plus rotation * controls when `controls` is
// given (rows beyond `modes` dropped); `controls`: the control curves' values
// in sd, controls->num_controls() entries with `controls`, else
// controls_used(a) (0 without a curve); the pose channels (0 without a curve).
// Without `controls` the control curves are not added to the modes (the
// app adds them itself). Precondition with `controls`: check_controls passed
// (control curves beyond the model's controls are skipped).
struct Sample {
  Eigen::VectorXf modes;                    // sd
  Eigen::VectorXf controls;                 // sd
  std::array<float, kPoseChannels> pose{};  // degrees, mm
};
Sample evaluate(const Animation& a, double t, int modes,
                const pca::LocalControls* controls = nullptr);
bool has_pose(const Animation& a);
bool has_controls(const Animation& a);
// One more than the highest mode a curve or a preset drives (0: none).
int modes_used(const Animation& a);
// One more than the highest control a curve drives (0: none).
int controls_used(const Animation& a);
// The control curves against a model's local controls: each index below
// num_controls(), each curve's name (when it has one) that control's name.
// Throws hf::Error naming `name` (the file), the curve and both names.
void check_controls(const Animation& a, const pca::LocalControls& controls,
                    const std::filesystem::path& name);
// Names every control curve after its control (indices beyond are left
// alone): what the app does before it writes the keys.
void name_controls(Animation& a, const pca::LocalControls& controls);
// The pose channels as a rotation (unit quaternion) and a translation (mm).
Eigen::Quaternionf pose_rotation(const std::array<float, kPoseChannels>& pose);

// Sampled at a.fps from 0 to duration(): N = ceil(duration * fps) + 1
// samples (duration * fps + 1 when that is whole), at i / fps and the last at
// duration() exactly. `modes` columns in sd (evaluate with `controls`: the
// mode curves plus the controls); the pose when the animation has pose
// curves. This is what the glTF and per-frame mesh exports take. An
// animation with control curves needs `controls` (hf::Error otherwise;
// `modes` is then normally the model's K: track_modes()).
gltf::ParamTrack sample_track(const Animation& a, int modes,
                              const pca::LocalControls* controls = nullptr);
int sample_count(const Animation& a);
// The columns sample_track should give: modes_used() (at least one), and
// every mode (controls->num_controls()) when there are control curves.
int track_modes(const Animation& a, const pca::LocalControls* controls);
// A parameter track file (heightface-params) or a keyframe file
// (heightface-keys, sampled with sample_track at track_modes() modes).
// Throws hf::Error naming the file; without a model, also for a keyframe
// file with control curves. With the model, its local controls (`controls`
// when the caller has them, else compute_local_controls: deterministic, but
// seconds on a large model) are used when, and only when, the file has
// control curves, and checked against them (check_controls).
gltf::ParamTrack read_track_or_keys(const std::filesystem::path& path);
gltf::ParamTrack read_track_or_keys(const std::filesystem::path& path,
                                    const pca::AppearanceModel& model,
                                    const pca::LocalControls* controls = nullptr);

std::string keys_to_json(const Animation& a);
// Throws hf::Error naming `name`, the key path and the problem.
Animation parse_keys(std::string_view text, const std::filesystem::path& name);
Animation read_keys(const std::filesystem::path& path);
// Writes atomically.
void write_keys(const std::filesystem::path& path, const Animation& a);
// The "format" field of a JSON file ("heightface-keys", "heightface-params"),
// empty when it has none or is not JSON: which reader to use.
std::string file_format(std::string_view text);

// The face at `w` of the way from `from` to `preset` (sd; w in [0, 1]; the
// preset's missing modes are 0): from + w (preset - from).
std::vector<float> blend_toward(const std::vector<float>& from, const Preset& preset, float w);

}  // namespace hf::anim
