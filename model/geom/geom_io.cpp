#include "model/geom/geom_io.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace hf::geom {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string frame_stem(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%04d", frame);
  return buf;
}

template <typename M>
json rows_to_json(const M& m) {
  json a = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    a.push_back(r);
  }
  return a;
}

template <typename M>
M rows_from_json(const json& a, const fs::path& file, const char* what) {
  if (!a.is_array())
    throw parse_error(file, 0, std::string("\"") + what + "\" must be an array of rows");
  M m(static_cast<Eigen::Index>(a.size()), M::ColsAtCompileTime);
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_array() || a[i].size() != static_cast<size_t>(M::ColsAtCompileTime))
      throw parse_error(
          file, 0,
          std::string("row ") + std::to_string(i) + " of \"" + what + "\" has the wrong length");
    for (Eigen::Index j = 0; j < M::ColsAtCompileTime; ++j)
      m(static_cast<Eigen::Index>(i), j) = a[i][static_cast<size_t>(j)].get<typename M::Scalar>();
  }
  return m;
}

json parse_json_file(const fs::path& path) {
  std::string text = read_file(path);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    throw parse_error(path, 0, std::string("not valid JSON (") + e.what() + ")");
  }
}

cv::Mat read_image(const fs::path& path, int flags) {
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty())
    throw Error(path.string() + ": cannot read the image; is the encoded folder complete?");
  return m;
}

}  // namespace

void write_topology(const fs::path& path, const CoarseTopology& t) {
  json j;
  j["image_size"] = t.image_size;
  j["img_scale"] = {t.img_scale.x(), t.img_scale.y()};
  j["img_offset"] = {t.img_offset.x(), t.img_offset.y()};
  j["triangles"] = rows_to_json(t.triangles);
  j["mean_px"] = rows_to_json(t.mean_px);
  j["mean_img"] = rows_to_json(t.mean_img);
  json used = json::array();
  for (Eigen::Index i = 0; i < t.used.size(); ++i) used.push_back(static_cast<bool>(t.used(i)));
  j["used"] = used;
  j["ray_smoothing"] = t.ray_smoothing;
  j["ray_base"] = to_string(t.ray_base);
  write_file_atomic(path, j.dump(1));
}

CoarseTopology read_topology(const fs::path& path) {
  json j = parse_json_file(path);
  CoarseTopology t;
  try {
    t.image_size = j.at("image_size").get<int>();
    const json& sc = j.at("img_scale");
    t.img_scale = sc.is_array() ? Eigen::Vector2f(sc.at(0).get<float>(), sc.at(1).get<float>())
                                : Eigen::Vector2f::Constant(sc.get<float>());
    t.img_offset = Eigen::Vector2f(j.at("img_offset").at(0).get<float>(),
                                   j.at("img_offset").at(1).get<float>());
    t.triangles = rows_from_json<MatX3i>(j.at("triangles"), path, "triangles");
    t.mean_px = rows_from_json<MatX2f>(j.at("mean_px"), path, "mean_px");
    t.mean_img = rows_from_json<MatX2f>(j.at("mean_img"), path, "mean_img");
    const json& used = j.at("used");
    t.used.resize(static_cast<Eigen::Index>(used.size()));
    for (size_t i = 0; i < used.size(); ++i)
      t.used(static_cast<Eigen::Index>(i)) = used[i].get<bool>();
    t.ray_smoothing = j.value("ray_smoothing", 0);  // 0: written before the rays were smoothed
    // "linear": written before the rays started on the PN triangles.
    const std::string base = j.value("ray_base", std::string("linear"));
    if (!ray_base_from_string(base, &t.ray_base))
      throw parse_error(path, 0, "\"ray_base\" \"" + base + "\" is neither \"linear\" nor \"pn\"");
  } catch (const json::exception& e) {
    throw parse_error(path, 0, std::string("malformed topology (") + e.what() + ")");
  }
  const Eigen::Index L = t.mean_px.rows();
  if (t.ray_smoothing < 0 || t.ray_smoothing > 16)
    throw parse_error(
        path, 0,
        "\"ray_smoothing\" " + std::to_string(t.ray_smoothing) + " is out of range (0..16)");
  if (t.mean_img.rows() != L || t.used.size() != L || t.image_size < 8)
    throw parse_error(path, 0, "inconsistent topology (landmark counts differ or image too small)");
  if (t.triangles.size() > 0 && (t.triangles.minCoeff() < 0 || t.triangles.maxCoeff() >= L))
    throw parse_error(path, 0, "a triangle indexes a landmark that does not exist");
  return t;
}

void write_encoded_frame(const fs::path& dir, const EncodedFrame& enc) {
  const std::string stem = frame_stem(enc.frame);
  json j;
  j["frame"] = enc.frame;
  j["shape3d"] = rows_to_json(enc.shape3d);
  j["px"] = rows_to_json(enc.px);
  json st = json::array();
  for (LiftStatus s : enc.status)
    st.push_back(s == LiftStatus::OnSurface ? "on_surface"
                 : s == LiftStatus::InHole  ? "in_hole"
                 : s == LiftStatus::OffScan ? "off_scan"
                                            : "not_tracked");
  j["status"] = st;
  j["height_png"] = {{"scale_mm", kHeightScaleMm}, {"offset_mm", kHeightOffsetMm}};
  write_file_atomic(dir / (stem + ".json"), j.dump(1));
  if (!enc.texture.empty()) {
    cv::Mat t8;
    enc.texture.convertTo(t8, CV_8U, 255.0);
    write_image_atomic(dir / (stem + "_texture.png"), t8);
  }
  if (!enc.height.empty()) {
    cv::Mat h16;
    enc.height.convertTo(h16, CV_16U, 1.0 / kHeightScaleMm, -kHeightOffsetMm / kHeightScaleMm);
    write_image_atomic(dir / (stem + "_height.png"), h16);
  }
  if (!enc.missing.empty()) write_image_atomic(dir / (stem + "_missing.png"), enc.missing);
  if (!enc.mask.empty() && !fs::exists(dir / "mask.png"))
    write_image_atomic(dir / "mask.png", enc.mask);
}

EncodedFrame read_encoded_frame(const fs::path& dir, int frame) {
  const std::string stem = frame_stem(frame);
  const fs::path jp = dir / (stem + ".json");
  json j = parse_json_file(jp);
  EncodedFrame enc;
  enc.frame = frame;
  float scale = kHeightScaleMm, offset = kHeightOffsetMm;
  try {
    enc.shape3d = rows_from_json<MatX3f>(j.at("shape3d"), jp, "shape3d");
    enc.px = rows_from_json<MatX2f>(j.at("px"), jp, "px");
    for (const auto& s : j.at("status")) {
      const std::string v = s.get<std::string>();
      enc.status.push_back(v == "on_surface" ? LiftStatus::OnSurface
                           : v == "in_hole"  ? LiftStatus::InHole
                           : v == "off_scan" ? LiftStatus::OffScan
                                             : LiftStatus::NotTracked);
    }
    if (j.contains("height_png")) {
      scale = j["height_png"].at("scale_mm").get<float>();
      offset = j["height_png"].at("offset_mm").get<float>();
    }
  } catch (const json::exception& e) {
    throw parse_error(jp, 0, std::string("malformed encoded frame (") + e.what() + ")");
  }
  cv::Mat t8 = read_image(dir / (stem + "_texture.png"), cv::IMREAD_COLOR);
  t8.convertTo(enc.texture, CV_32FC3, 1 / 255.0);
  cv::Mat h16 = read_image(dir / (stem + "_height.png"), cv::IMREAD_UNCHANGED);
  if (h16.type() != CV_16UC1)
    throw Error((dir / (stem + "_height.png")).string() + ": not a 16-bit grey image.");
  h16.convertTo(enc.height, CV_32FC1, scale, offset);
  enc.missing = read_image(dir / (stem + "_missing.png"), cv::IMREAD_GRAYSCALE);
  if (fs::exists(dir / "mask.png")) enc.mask = read_image(dir / "mask.png", cv::IMREAD_GRAYSCALE);
  return enc;
}

}  // namespace hf::geom
