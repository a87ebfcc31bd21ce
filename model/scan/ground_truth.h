#pragma once
// ground_truth/points.json, written by generators only: the same material
// points of the skin followed through every frame, in texture pixels and mm.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hf {

struct GroundTruthPoints {
  std::vector<std::string> names;  // #P; the named features first
  // frames[f][p]: nullopt when point p is hidden in frame f.
  std::vector<std::vector<std::optional<Eigen::Vector2f>>> uv_px;
  std::vector<std::vector<std::optional<Eigen::Vector3f>>> xyz;
};

GroundTruthPoints read_ground_truth_points(const std::filesystem::path& path);
void write_ground_truth_points(const std::filesystem::path& path, const GroundTruthPoints& gt);

}  // namespace hf
