#pragma once
// Calibrated cameras of a multi-camera rig: cameras.json (docs/scan-format-cameras.md)
// in OpenCV's conventions, projection through the lens model, and the CPU
// z-buffer rasterisation of a mesh into a camera (depth maps for visibility,
// images for the rig simulation).
//
// Conventions (OpenCV, cv::projectPoints):
//   x_cam = R * X + t            world (mm, y up, subject looking toward +z) to camera
//   camera axes                  x right, y down, z forward (into the scene)
//   x' = x/z, y' = y/z, r2 = x'^2 + y'^2
//   x'' = x' (1 + k1 r2 + k2 r2^2 + k3 r2^3) + 2 p1 x'y' + p2 (r2 + 2 x'^2)
//   y'' = y' (1 + k1 r2 + k2 r2^2 + k3 r2^3) + p1 (r2 + 2 y'^2) + 2 p2 x'y'
//   (u, v) = (fx x'' + cx, fy y'' + cy)   OpenCV pixel coordinates: the centre
//                                         of the top-left pixel is (0, 0)
// (The project's texture convention puts that centre at (0.5, 0.5); the
// conversion is done where camera images are sampled.)
#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "model/core/mesh.h"

namespace hf::ingest {

struct Camera {
  std::string name;     // also names its images: <frame stem>_<name>.png
  cv::Size image_size;  // px
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();  // k1 k2 p1 p2 k3
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world to camera rotation
  Eigen::Vector3d t = Eigen::Vector3d::Zero();      // world to camera translation, mm
  bool colour_reference = false;  // fusion keeps this camera's colours as they are

  // The camera centre in world coordinates, mm.
  Eigen::Vector3d centre() const { return -R.transpose() * t; }
  // Projects a world point through the full lens model to OpenCV pixel
  // coordinates; `depth` receives z_cam (mm; <= 0 behind the camera).
  Eigen::Vector2d project(const Eigen::Vector3d& X, double* depth = nullptr) const;
};

// cameras.json. Throws hf::Error naming the file and the camera on a missing
// or malformed field (K not 3x3, distortion not 4, 5 or more numbers, R not a
// rotation, image_size not two positive integers, duplicate names).
std::vector<Camera> parse_cameras_json(std::string_view text, const std::filesystem::path& name);
std::vector<Camera> read_cameras_json(const std::filesystem::path& path);
void write_cameras_json(const std::filesystem::path& path, const std::vector<Camera>& cameras);

// The image of camera `camera_name` for the frame whose mesh is `mesh_path`:
// <folder>/<mesh stem>_<camera_name>.{png,jpg,jpeg,bmp} (the first that exists).
// Throws hf::Error naming the expected file when none exists.
std::filesystem::path camera_image_path(const std::filesystem::path& mesh_path,
                                        const std::string& camera_name);
// Reads every camera's image of a frame (CV_8UC3 BGR), checking each against
// its calibrated image_size. Throws hf::Error naming the file.
std::vector<cv::Mat> read_camera_images(const std::filesystem::path& mesh_path,
                                        const std::vector<Camera>& cameras);

// A mesh rasterised into a camera image by a CPU z-buffer: corners projected
// through the full lens model, triangles filled in the distorted image (small
// scan triangles make the piecewise-linear error negligible), perspective-
// correct barycentrics, nearest surface wins.
//   face   CV_32SC1, -1 where no surface
//   bary   CV_32FC3, perspective-correct barycentrics of the surface point
//   depth  CV_32FC1, z_cam in mm, +inf where no surface
struct CameraRaster {
  cv::Mat face;
  cv::Mat bary;
  cv::Mat depth;
};
CameraRaster rasterise_camera(const Mesh& mesh, const Camera& camera);

}  // namespace hf::ingest
