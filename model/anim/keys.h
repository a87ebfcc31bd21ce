#pragma once
// An authored animation: key curves on the model's modes and the head pose,
// what the app's timeline edits and `heightface-cli export --animation
// keys.json` reads (docs/animation.md).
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
//                                        "control": I (reserved for the local controls of
//                                          issue 15 item 5(b); rejected by this version)
//         "interpolation": "cubic",    "step" | "linear" | "cubic" (monotone cubic Hermite)
//         "keys": [[0.0, 0.0], ...] }, at least one [time s >= 0, value]; times strictly
//                                      increasing
//       ...
//     ],
//     "presets": [                     optional: named expressions to blend toward
//       { "name": "smile", "modes": [0.5, -1.2] } ]   values in sd, the first P modes
//   }
// Before its first key a curve holds its first value, after its last key its
// last value; modes and pose channels without a curve stay at 0; the
// animation lasts until the last key of any curve. Two curves on one target
// are an error; so is any unknown key (messages name the key path).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/gltf/param_track.h"

namespace hf::anim {

enum class Interpolation { Step, Linear, Cubic };

// The head pose's channels: yaw, pitch, roll in degrees (R = Ry(yaw)
// Rx(pitch) Rz(roll), about the model's origin), x, y, z translation in mm.
enum class PoseChannel { Yaw, Pitch, Roll, X, Y, Z };
inline constexpr int kPoseChannels = 6;
const char* pose_channel_name(PoseChannel c);  // "yaw", .. "z"

// What a curve drives. Control is reserved for the local controls (issue 15
// item 5(b)): the type has room for it, the reader does not accept it yet.
struct Target {
  enum class Kind { Mode, Pose, Control } kind = Kind::Mode;
  int index = 0;  // the mode, PoseChannel, or control
  bool operator==(const Target&) const = default;
  auto operator<=>(const Target&) const = default;
};
std::string target_name(const Target& t);  // "mode 1" (1-based, as the sliders), "yaw", ..

struct Key {
  double t = 0.0;  // seconds
  double v = 0.0;  // sd (modes), degrees or mm (pose)
  bool operator==(const Key&) const = default;
};

struct Curve {
  Target target;
  Interpolation interpolation = Interpolation::Cubic;
  std::vector<Key> keys;  // at least one, times strictly increasing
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

// The whole animation at time t: `modes` mode values in sd (modes without a
// curve 0) and the pose channels (0 without a curve).
struct Sample {
  Eigen::VectorXf modes;                    // sd
  std::array<float, kPoseChannels> pose{};  // degrees, mm
};
Sample evaluate(const Animation& a, double t, int modes);
bool has_pose(const Animation& a);
// One more than the highest mode a curve or a preset drives (0: none).
int modes_used(const Animation& a);
// The pose channels as a rotation (unit quaternion) and a translation (mm).
Eigen::Quaternionf pose_rotation(const std::array<float, kPoseChannels>& pose);

// Sampled at a.fps from 0 to duration(): N = ceil(duration * fps) + 1
// samples (duration * fps + 1 when that is whole), at i / fps and the last at
// duration() exactly. `modes` columns in sd; the pose when the animation has
// pose curves. This is what the glTF and per-frame mesh exports take.
gltf::ParamTrack sample_track(const Animation& a, int modes);
int sample_count(const Animation& a);
// A parameter track file (heightface-params) or a keyframe file
// (heightface-keys, sampled with sample_track at modes_used() modes, at
// least one), told apart by its "format". Throws hf::Error naming the file.
gltf::ParamTrack read_track_or_keys(const std::filesystem::path& path);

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
