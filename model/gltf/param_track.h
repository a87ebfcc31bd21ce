#pragma once
// A parameter track: model parameters (and optionally the head pose) over
// time, what the app's slider recorder writes and `heightface-cli export
// --animation FILE` reads (also documented in docs/export.md).
//
// File format (JSON):
//   {
//     "format": "heightface-params",   required, exactly this string
//     "version": 1,                    required
//     "units": "sd",                   "sd": params[k] in standard deviations of mode k
//                                      (sqrt of its eigenvalue); "model": the model's own
//                                      units (b_k); default "sd"
//     "frames": [                      at least one; times strictly increasing, >= 0
//       { "time": 0.0,                 seconds
//         "params": [0.5, -1.2],       the first P modes (P may be fewer than the model's;
//                                      the rest are 0); the same P in every frame
//         "pose": {                    optional, in every frame or in none:
//           "rotation": [x, y, z, w],  unit quaternion, frame = scale * R * model + t
//           "translation": [x, y, z],  mm
//           "scale": 1.0 } },          optional, default 1
//       ...
//     ]
//   }
// Unknown keys are errors, so a typo does not pass silently.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "model/core/mesh.h"

namespace hf::gltf {

enum class ParamUnits { StdDev, Model };

struct ParamTrack {
  ParamUnits units = ParamUnits::StdDev;
  std::vector<float> times;  // N seconds
  Eigen::MatrixXf params;    // N x P
  // Pose: no rotation, or N rotations; then translation N x 3 or empty,
  // scale N entries or empty (each optional, the same in every frame).
  std::vector<Eigen::Quaternionf> rotation;
  MatX3f translation;
  std::vector<float> scale;

  int num_frames() const { return static_cast<int>(times.size()); }
  bool has_pose() const { return !rotation.empty(); }
};

std::string param_track_to_json(const ParamTrack& track);
// Throws hf::Error naming `name`, the frame and the problem.
ParamTrack parse_param_track(std::string_view text, const std::filesystem::path& name);
ParamTrack read_param_track(const std::filesystem::path& path);
// Writes atomically.
void write_param_track(const std::filesystem::path& path, const ParamTrack& track);

}  // namespace hf::gltf
