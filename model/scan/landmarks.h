#pragma once
// Landmarks a person placed on the first frame's texture: landmarks.json and
// the iBUG 68-point .pts format. Pixels, origin top-left, x right, y down.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hf {

struct Landmark {
  std::string name;
  Eigen::Vector2f px;
};

struct LandmarkSet {
  int image_width = 0, image_height = 0;  // 0 when the file does not say
  std::vector<Landmark> landmarks;
};

// Reads landmarks.json or a .pts file (by extension). Throws hf::Error naming
// the file, the line (where there is one) and the problem.
LandmarkSet read_landmarks(const std::filesystem::path& path);
LandmarkSet parse_landmarks_json(std::string_view text, const std::filesystem::path& name);
LandmarkSet parse_pts(std::string_view text, const std::filesystem::path& name);

// Throws hf::Error naming the first landmark (index and name) that lies off a
// width x height image, i.e. outside [0, width] x [0, height] px. `name` is the
// file the landmarks came from.
void check_landmarks_on_image(const LandmarkSet& set, int width, int height,
                              const std::filesystem::path& name);

// Writes landmarks.json atomically.
void write_landmarks_json(const std::filesystem::path& path, const LandmarkSet& set);
// Writes an iBUG .pts file atomically.
void write_pts(const std::filesystem::path& path, const LandmarkSet& set);

}  // namespace hf
