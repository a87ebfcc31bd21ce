#include "model/ingest/cameras.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/ingest/image_ops.h"

namespace hf::ingest {
namespace fs = std::filesystem;
using nlohmann::json;

Eigen::Vector2d Camera::project(const Eigen::Vector3d& X, double* depth) const {
  const Eigen::Vector3d c = R * X + t;
  if (depth) *depth = c.z();
  const double x = c.x() / c.z(), y = c.y() / c.z();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
  const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
  return {K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2)};
}

namespace {

Error camera_error(const fs::path& file, const std::string& camera, const std::string& problem) {
  return Error(file.string() + ": camera \"" + camera + "\": " + problem +
               " (see docs/scan-format-cameras.md for the layout of cameras.json)");
}

Eigen::Matrix3d read_3x3(const json& j, const fs::path& file, const std::string& cam,
                         const char* field) {
  if (!j.contains(field)) throw camera_error(file, cam, std::string("missing \"") + field + "\"");
  const json& m = j.at(field);
  Eigen::Matrix3d out;
  // Either [[a,b,c],[d,e,f],[g,h,i]] or nine numbers row by row.
  if (m.is_array() && m.size() == 3 && m[0].is_array()) {
    for (int r = 0; r < 3; ++r) {
      if (!m[r].is_array() || m[r].size() != 3)
        throw camera_error(file, cam, std::string("\"") + field + "\" must be a 3x3 matrix");
      for (int c = 0; c < 3; ++c) {
        if (!m[r][c].is_number())
          throw camera_error(file, cam, std::string("\"") + field + "\" holds a non-number");
        out(r, c) = m[r][c].get<double>();
      }
    }
  } else if (m.is_array() && m.size() == 9) {
    for (int i = 0; i < 9; ++i) {
      if (!m[i].is_number())
        throw camera_error(file, cam, std::string("\"") + field + "\" holds a non-number");
      out(i / 3, i % 3) = m[i].get<double>();
    }
  } else {
    throw camera_error(file, cam, std::string("\"") + field + "\" must be a 3x3 matrix");
  }
  return out;
}

}  // namespace

std::vector<Camera> parse_cameras_json(std::string_view text, const fs::path& name) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(name.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("cameras") || !j["cameras"].is_array() || j["cameras"].empty())
    throw Error(name.string() +
                ": expected an object with a non-empty \"cameras\" array "
                "(see docs/scan-format-cameras.md)");
  std::vector<Camera> cams;
  std::set<std::string> names;
  for (size_t i = 0; i < j["cameras"].size(); ++i) {
    const json& c = j["cameras"][i];
    Camera cam;
    cam.name = "#" + std::to_string(i);
    if (!c.is_object()) throw camera_error(name, cam.name, "must be an object");
    if (c.contains("name")) {
      if (!c["name"].is_string() || c["name"].get<std::string>().empty())
        throw camera_error(name, cam.name, "\"name\" must be a non-empty string");
      cam.name = c["name"].get<std::string>();
    } else {
      cam.name = "cam" + std::to_string(i);
    }
    if (!names.insert(cam.name).second)
      throw camera_error(name, cam.name, "the name is used twice");
    if (!c.contains("image_size") || !c["image_size"].is_array() || c["image_size"].size() != 2 ||
        !c["image_size"][0].is_number_integer() || !c["image_size"][1].is_number_integer() ||
        c["image_size"][0].get<int>() <= 0 || c["image_size"][1].get<int>() <= 0)
      throw camera_error(name, cam.name, "\"image_size\" must be [width, height] in pixels");
    cam.image_size = cv::Size(c["image_size"][0].get<int>(), c["image_size"][1].get<int>());
    cam.K = read_3x3(c, name, cam.name, "K");
    if (!(cam.K(0, 0) > 0) || !(cam.K(1, 1) > 0) || cam.K(1, 0) != 0 || cam.K(2, 0) != 0 ||
        cam.K(2, 1) != 0 || cam.K(2, 2) != 1)
      throw camera_error(name, cam.name,
                         "\"K\" must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0");
    if (c.contains("distortion")) {
      const json& d = c["distortion"];
      if (!d.is_array() || (d.size() != 4 && d.size() < 5))
        throw camera_error(name, cam.name,
                           "\"distortion\" must be [k1, k2, p1, p2] or [k1, k2, p1, p2, k3]");
      for (size_t k = 0; k < d.size(); ++k) {
        if (!d[k].is_number())
          throw camera_error(name, cam.name, "\"distortion\" holds a non-number");
        const double v = d[k].get<double>();
        if (k < 5)
          cam.distortion[static_cast<int>(k)] = v;
        else if (v != 0)
          throw camera_error(name, cam.name,
                             "rational or thin-prism distortion (more than 5 "
                             "non-zero coefficients) is not supported");
      }
    }
    cam.R = read_3x3(c, name, cam.name, "R");
    if ((cam.R * cam.R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
        std::abs(cam.R.determinant() - 1) > 1e-3)
      throw camera_error(name, cam.name,
                         "\"R\" is not a rotation matrix (orthonormal, determinant 1)");
    if (!c.contains("t") || !c["t"].is_array() || c["t"].size() != 3)
      throw camera_error(name, cam.name, "\"t\" must be [tx, ty, tz] in mm");
    for (int k = 0; k < 3; ++k) {
      if (!c["t"][k].is_number()) throw camera_error(name, cam.name, "\"t\" holds a non-number");
      cam.t[k] = c["t"][k].get<double>();
    }
    if (c.contains("colour_reference")) {
      if (!c["colour_reference"].is_boolean())
        throw camera_error(name, cam.name, "\"colour_reference\" must be true or false");
      cam.colour_reference = c["colour_reference"].get<bool>();
    }
    cams.push_back(cam);
  }
  return cams;
}

std::vector<Camera> read_cameras_json(const fs::path& path) {
  return parse_cameras_json(read_file(path), path);
}

void write_cameras_json(const fs::path& path, const std::vector<Camera>& cameras) {
  json arr = json::array();
  for (const Camera& c : cameras) {
    json K = json::array(), R = json::array();
    for (int r = 0; r < 3; ++r) {
      K.push_back({c.K(r, 0), c.K(r, 1), c.K(r, 2)});
      R.push_back({c.R(r, 0), c.R(r, 1), c.R(r, 2)});
    }
    arr.push_back(
        {{"name", c.name},
         {"image_size", {c.image_size.width, c.image_size.height}},
         {"K", K},
         {"distortion",
          {c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3], c.distortion[4]}},
         {"R", R},
         {"t", {c.t[0], c.t[1], c.t[2]}},
         {"colour_reference", c.colour_reference}});
  }
  json j = {{"convention", "opencv"}, {"units", "mm"}, {"cameras", arr}};
  write_file_atomic(path, j.dump(2) + "\n");
}

fs::path camera_image_path(const fs::path& mesh_path, const std::string& camera_name) {
  const fs::path base = mesh_path.parent_path() / (mesh_path.stem().string() + "_" + camera_name);
  for (const char* ext : {".png", ".jpg", ".jpeg", ".bmp", ".PNG", ".JPG"}) {
    fs::path p = base;
    p += ext;
    if (fs::exists(p)) return p;
  }
  throw Error(base.string() + ".png: camera \"" + camera_name + "\"'s image of frame " +
              mesh_path.filename().string() +
              " is missing; every camera in cameras.json needs "
              "an image <frame stem>_<camera name>.png beside the frame's mesh");
}

std::vector<cv::Mat> read_camera_images(const fs::path& mesh_path,
                                        const std::vector<Camera>& cameras) {
  std::vector<cv::Mat> images;
  for (const Camera& c : cameras) {
    const fs::path p = camera_image_path(mesh_path, c.name);
    cv::Mat img = cv::imread(p.string(), cv::IMREAD_COLOR);
    if (img.empty())
      throw Error(p.string() + ": cannot decode the image; is it a valid PNG, JPG or BMP?");
    if (img.size() != c.image_size)
      throw Error(p.string() + ": the image is " + std::to_string(img.cols) + "x" +
                  std::to_string(img.rows) + " but cameras.json calibrates camera \"" + c.name +
                  "\" for " + std::to_string(c.image_size.width) + "x" +
                  std::to_string(c.image_size.height) + "; recalibrate or resize");
    images.push_back(img);
  }
  return images;
}

CameraRaster rasterise_camera(const Mesh& mesh, const Camera& camera) {
  const int W = camera.image_size.width, H = camera.image_size.height;
  CameraRaster r;
  r.face = cv::Mat(camera.image_size, CV_32SC1, cv::Scalar(-1));
  r.bary = cv::Mat(camera.image_size, CV_32FC3, cv::Scalar(0, 0, 0));
  r.depth =
      cv::Mat(camera.image_size, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  // Beyond about 1.5 times the image's half-diagonal the polynomial lens model
  // can fold back; corners out there are not projected.
  const double hx = std::max(camera.K(0, 2), W - camera.K(0, 2)) / camera.K(0, 0);
  const double hy = std::max(camera.K(1, 2), H - camera.K(1, 2)) / camera.K(1, 1);
  const double r2max = 2.25 * (hx * hx + hy * hy);
  const int nv = mesh.num_vertices();
  std::vector<Eigen::Vector2f> px(nv);
  std::vector<float> z(nv);
  std::vector<char> ok(nv);
  for (int i = 0; i < nv; ++i) {
    const Eigen::Vector3d X = mesh.V.row(i).transpose().cast<double>();
    const Eigen::Vector3d c = camera.R * X + camera.t;
    ok[i] = c.z() > 1.0 && (c.x() * c.x() + c.y() * c.y()) / (c.z() * c.z()) < r2max;
    double d = 0;
    const Eigen::Vector2d p = camera.project(X, &d);
    px[i] = Eigen::Vector2f(static_cast<float>(p.x() + 0.5), static_cast<float>(p.y() + 0.5));
    z[i] = static_cast<float>(d);
  }
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    if (!ok[a] || !ok[b] || !ok[c]) continue;
    const float iz[3] = {1.f / z[a], 1.f / z[b], 1.f / z[c]};
    rasterise_triangle(px[a], px[b], px[c], W, H, [&](int x, int y, float b0, float b1, float b2) {
      const float w0 = b0 * iz[0], w1 = b1 * iz[1], w2 = b2 * iz[2];
      const float s = w0 + w1 + w2;
      const float depth = 1.f / s;
      float& best = r.depth.at<float>(y, x);
      if (depth >= best) return;
      best = depth;
      r.face.at<int>(y, x) = f;
      r.bary.at<cv::Vec3f>(y, x) = cv::Vec3f(w0 / s, w1 / s, w2 / s);
    });
  }
  return r;
}

}  // namespace hf::ingest
