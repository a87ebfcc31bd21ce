// A scan folder on disk (docs/scan-format.md): lists and validates at open, then
// reads one frame at a time.
#include "model/scan/scan_folder.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/core/json_util.h"
#include "model/scan/mesh_io.h"

namespace hf {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr float kMaxCoordinateMm = 1e5f;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string size_text(cv::Size s) {
  return std::to_string(s.width) + " x " + std::to_string(s.height);
}

// The first `limit` bytes of a file ("" when it cannot be read: the full read reports that).
std::string head_of(const fs::path& path, size_t limit) {
  std::string s(limit, '\0');
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return {};
  s.resize(std::fread(s.data(), 1, limit, f));
  std::fclose(f);
  return s;
}

// The value after `key` on the first line of `text` that starts with it, trimmed.
std::string line_value(std::string_view text, std::string_view key) {
  size_t pos = 0;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view l = text.substr(pos, eol - pos);
    pos = eol + 1;
    while (!l.empty() && (l.front() == ' ' || l.front() == '\t')) l.remove_prefix(1);
    if (l.size() > key.size() && l.substr(0, key.size()) == key &&
        (l[key.size()] == ' ' || l[key.size()] == '\t')) {
      l.remove_prefix(key.size());
      while (!l.empty() && std::isspace(static_cast<unsigned char>(l.front()))) l.remove_prefix(1);
      while (!l.empty() && std::isspace(static_cast<unsigned char>(l.back()))) l.remove_suffix(1);
      return std::string(l);
    }
    if (key == "comment TextureFile" && l.substr(0, 10) == "end_header") break;
  }
  return {};
}

// The texture of one frame: the OBJ's mtllib -> map_Kd (or a PLY's "comment
// TextureFile"), else the .mtl of the same stem, else an image of the same stem.
fs::path resolve_texture(const fs::path& mesh) {
  const fs::path dir = mesh.parent_path();
  const std::string ext = lower(mesh.extension().string());
  // mtllib is written at the top of an OBJ; looking at its first 16 KB avoids reading
  // every frame at open.
  const std::string head = head_of(mesh, 16384);
  std::vector<fs::path> tried;
  if (ext == ".obj") {
    std::vector<fs::path> mtls;
    if (std::string lib = line_value(head, "mtllib"); !lib.empty()) {
      std::replace(lib.begin(), lib.end(), '\\', '/');
      mtls.push_back(dir / lib);
    }
    fs::path same = mesh;
    same.replace_extension(".mtl");
    if (mtls.empty() || mtls[0] != same) mtls.push_back(same);
    for (const fs::path& mtl : mtls) {
      if (!fs::exists(mtl)) continue;
      fs::path tex = read_mtl_map_kd(mtl);
      if (tex.empty()) continue;
      if (!fs::exists(tex))
        throw Error(tex.string() + ": the texture named by map_Kd in " + mtl.string() +
                    " does not exist; add the image or fix the .mtl");
      return tex;
    }
  } else if (ext == ".ply") {
    if (std::string t = line_value(head, "comment TextureFile"); !t.empty()) {
      fs::path tex = dir / t;
      if (fs::exists(tex)) return tex;
      tried.push_back(tex);
    }
  }
  for (const char* e : {".png", ".jpg", ".jpeg", ".bmp", ".PNG", ".JPG", ".JPEG", ".BMP"}) {
    fs::path tex = mesh;
    tex.replace_extension(e);
    if (fs::exists(tex)) return tex;
  }
  fs::path expected = mesh;
  expected.replace_extension(".png");
  throw Error(expected.string() + ": the texture of " + mesh.filename().string() +
              " is missing (looked for .png, .jpg, .jpeg, .bmp of the same name" +
              (ext == ".obj" ? std::string(" and a map_Kd in its .mtl") : std::string()) +
              "); add the frame's texture");
}

// The number a frame file's stem ends with ("frame_0012" -> 12), or -1.
long long trailing_number(const std::string& stem) {
  size_t k = stem.size();
  while (k > 0 && std::isdigit(static_cast<unsigned char>(stem[k - 1]))) --k;
  if (k == stem.size()) return -1;
  long long n = 0;
  for (size_t i = k; i < stem.size(); ++i) {
    n = n * 10 + (stem[i] - '0');
    if (n > 1000000000LL) return -2;
  }
  return n;
}

}  // namespace

SequenceInfo parse_sequence_json(std::string_view text, const fs::path& name) {
  const json j = detail::parse_json(text, name);
  if (!j.is_object())
    throw parse_error(name, 0,
                      "expected a JSON object such as {\"fps\": 30}; see the scan folder format");
  SequenceInfo info;
  auto field_error = [&](const std::string& field, const std::string& need) {
    return parse_error(name, 0, "field '" + field + "' " + need + "; fix the file");
  };
  if (auto it = j.find("fps"); it != j.end()) {
    double fps = detail::finite_number(*it, name, "fps");
    if (!(fps > 0) || fps > 1e6)
      throw field_error("fps", "must be a positive number of frames per second");
    info.fps = fps;
  }
  if (auto it = j.find("units"); it != j.end()) {
    if (!it->is_string()) throw field_error("units", "must be a string");
    if (it->get<std::string>() != "mm")
      throw field_error("units",
                        "is '" + it->get<std::string>() +
                            "' but only \"mm\" is supported (convert the meshes to millimetres)");
    info.units = "mm";
  }
  if (auto it = j.find("texture_projection"); it != j.end()) {
    if (!it->is_string()) throw field_error("texture_projection", "must be a string");
    const std::string p = it->get<std::string>();
    if (p == "cylindrical")
      info.projection = TextureProjection::Cylindrical;
    else if (p == "atlas")
      info.projection = TextureProjection::Atlas;
    else if (p == "cameras")
      info.projection = TextureProjection::Cameras;
    else
      throw field_error("texture_projection",
                        "is '" + p + "' but must be \"cylindrical\", \"atlas\" or \"cameras\"");
  }
  if (auto it = j.find("cylinder"); it != j.end()) {
    if (!it->is_object())
      throw field_error("cylinder", "must be an object {\"center\", \"y_range\"}");
    auto pair = [&](const char* key, double out[2]) {
      const std::string field = std::string("cylinder.") + key;
      const json& a = (*it)[key];
      if (!a.is_array() || a.size() != 2) throw field_error(field, "must be a list of two numbers");
      for (size_t k = 0; k < 2; ++k) {
        out[k] = detail::finite_number(a[k], name, field + "[" + std::to_string(k) + "]");
        if (std::abs(out[k]) > 1e7) throw field_error(field, "is out of range (more than 10 km)");
      }
    };
    if (it->contains("center")) {
      double c[2];
      pair("center", c);
      info.cylinder.cx = static_cast<float>(c[0]);
      info.cylinder.cz = static_cast<float>(c[1]);
    }
    if (it->contains("y_range")) {
      double y[2];
      pair("y_range", y);
      if (!(static_cast<float>(y[0]) < static_cast<float>(y[1])))
        throw field_error("cylinder.y_range", "must be increasing [y_min, y_max] in mm");
      info.cylinder.y0 = static_cast<float>(y[0]);
      info.cylinder.y1 = static_cast<float>(y[1]);
      info.y_range_given = true;
    }
  }
  return info;
}

cv::Mat read_texture_file(const fs::path& path) {
  if (!fs::exists(path))
    throw Error(path.string() + ": the texture does not exist; add the image or fix the name");
  cv::Mat img;
  try {
    img = cv::imread(path.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot read the image (" + e.what() +
                "); save it as PNG, JPG or BMP");
  }
  if (img.empty())
    throw Error(path.string() +
                ": cannot read the image (corrupt or not PNG, JPG or BMP); save it again");
  if (img.type() != CV_8UC3) img.convertTo(img, CV_8UC3);
  return img;
}

ScanFolder::ScanFolder(const fs::path& dir) : dir_(dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(dir.string() + ": not a folder; give the scan folder (with frame_0000.obj, ...)");

  // Frames: *.obj / *.ply whose stem ends in a number, sorted by that number.
  std::map<long long, fs::path> by_number;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    const fs::path& p = entry.path();
    const std::string ext = lower(p.extension().string());
    if (ext != ".obj" && ext != ".ply") continue;
    const long long n = trailing_number(p.stem().string());
    if (n == -1) continue;
    if (n == -2) throw Error(p.string() + ": the frame number is too large; renumber the frames");
    auto [it, fresh] = by_number.emplace(n, p);
    if (!fresh)
      throw Error(p.string() + ": frame number " + std::to_string(n) + " is used twice (also by " +
                  it->second.filename().string() + "); remove or renumber one of them");
  }
  if (ec) throw Error(dir.string() + ": cannot list the folder (" + ec.message() + ")");
  if (by_number.empty())
    throw Error(
        dir.string() +
        ": no frames found; a scan folder holds frame_0000.obj (or .ply), frame_0001.obj, ... "
        "each with its texture");
  if (fs::path seq = dir / "sequence.json"; fs::exists(seq))
    info_ = parse_sequence_json(read_file(seq), seq);
  // A camera folder's frames have camera images instead of a texture
  // (docs/scan-format-cameras.md); model/ingest fuses them.
  const bool cameras = info_.projection == TextureProjection::Cameras;

  for (const auto& [n, p] : by_number) {
    FrameFiles f;
    f.number = static_cast<int>(n);
    f.mesh = p;
    if (!cameras) f.texture = resolve_texture(p);
    frames_.push_back(std::move(f));
  }

  texture_size_ = cameras ? fused_texture_size(dir) : read_texture_file(frames_[0].texture).size();

  if (!info_.y_range_given) {
    // docs/scan-format.md: the first frame's bounding box in y, padded by 5 % at both ends.
    const Mesh m0 = read_mesh(frames_[0].mesh);
    if (m0.num_vertices() == 0)
      throw Error(frames_[0].mesh.string() +
                  ": frame 0 has no vertices, so the cylinder's y range cannot be found; "
                  "fix the frame or give cylinder.y_range in sequence.json");
    const float lo = m0.V.col(1).minCoeff(), hi = m0.V.col(1).maxCoeff();
    const float pad = hi > lo ? 0.05f * (hi - lo) : 1.f;
    info_.cylinder.y0 = lo - pad;
    info_.cylinder.y1 = hi + pad;
  }

  fs::path lm_json = dir / "landmarks.json", lm_pts = dir / "landmarks.pts";
  const fs::path lm = fs::exists(lm_json) ? lm_json : lm_pts;
  if (fs::exists(lm)) {
    LandmarkSet set = read_landmarks(lm);
    if (set.image_width > 0 &&
        (set.image_width != texture_size_.width || set.image_height != texture_size_.height))
      throw Error(lm.string() + ": image_size is " + std::to_string(set.image_width) + " x " +
                  std::to_string(set.image_height) + " but the first frame's texture (" +
                  frames_[0].texture.filename().string() + ") is " + size_text(texture_size_) +
                  "; place the landmarks on that texture");
    check_landmarks_on_image(set, texture_size_.width, texture_size_.height, lm);
    landmarks_ = std::move(set);
  }

  has_mask_ = fs::exists(dir / "mask.png");
  if (has_mask_) read_mask();  // validates it now rather than halfway through a build
}

Frame ScanFolder::read_frame(int i) const {
  Frame fr;
  fr.index = i;
  fr.files = frames_.at(static_cast<size_t>(i));
  fr.mesh = read_mesh(fr.files.mesh);
  if (fr.mesh.num_faces() == 0)
    throw Error(fr.files.mesh.string() + ": frame " + std::to_string(i) +
                " has an empty mesh (no faces); re-export the frame or remove it from the folder");
  // A face scan in millimetres spans a few hundred mm; coordinates beyond 100 m mean
  // other units or a broken export, and would wreck every later stage.
  if (const float extent = fr.mesh.V.cwiseAbs().maxCoeff(); extent > kMaxCoordinateMm)
    throw Error(fr.files.mesh.string() + ": frame " + std::to_string(i) + " has a coordinate of " +
                std::to_string(extent) + " mm, more than " + std::to_string(int(kMaxCoordinateMm)) +
                " mm from the origin; export the scan in millimetres");
  if (!fr.mesh.has_uv()) {
    if (info_.projection == TextureProjection::Atlas)
      throw Error(
          fr.files.mesh.string() + ": frame " + std::to_string(i) +
          " has no texture coordinates, which an atlas texture needs; re-export it with vt");
    // A cylindrical texture's coordinates follow from the positions.
    fr.mesh.UV.resize(fr.mesh.V.rows(), 2);
    for (Eigen::Index v = 0; v < fr.mesh.V.rows(); ++v)
      fr.mesh.UV.row(v) = info_.cylinder.uv(fr.mesh.V.row(v).transpose()).transpose();
    fr.mesh.FUV = fr.mesh.F;
  }
  if (info_.projection != TextureProjection::Cameras) fr.texture = read_texture(i);
  return fr;
}

cv::Mat ScanFolder::read_texture(int i) const {
  const FrameFiles& f = frames_.at(static_cast<size_t>(i));
  if (info_.projection == TextureProjection::Cameras)
    throw Error(dir_.string() + ": frame " + std::to_string(i) +
                " has camera images, not a texture; "
                "fuse them first with `heightface-cli ingest " +
                dir_.string() + " OUT_DIR`");
  cv::Mat img = read_texture_file(f.texture);
  if (img.size() != texture_size_)
    throw Error(f.texture.string() + ": the texture of frame " + std::to_string(i) + " is " +
                size_text(img.size()) + " but frame 0's is " + size_text(texture_size_) +
                "; all textures of a sequence must have the same size");
  return img;
}

cv::Mat ScanFolder::read_mask() const {
  if (!has_mask_) return {};
  const fs::path path = dir_ / "mask.png";
  if (!fs::exists(path))
    throw Error(path.string() + ": the mask was removed while the folder was open; put it back");
  cv::Mat m;
  try {
    m = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw Error(path.string() + ": cannot read the mask (" + e.what() +
                "); save it as an 8-bit PNG");
  }
  if (m.empty()) throw Error(path.string() + ": cannot read the mask; save it as an 8-bit PNG");
  if (m.size() != texture_size_)
    throw Error(path.string() + ": the mask is " + size_text(m.size()) +
                " but the first frame's texture is " + size_text(texture_size_) +
                "; draw the mask on that texture, at its size");
  if (m.type() != CV_8UC1) m.convertTo(m, CV_8UC1);
  // White means "leave out"; anything lighter than mid-grey counts as white.
  cv::threshold(m, m, 127, 255, cv::THRESH_BINARY);
  return m;
}

cv::Size fused_texture_size(const fs::path& scan_dir) {
  const fs::path seq = scan_dir / "sequence.json";
  cv::Size size(1024, 1024);
  if (!fs::exists(seq)) return size;
  json j;
  try {
    j = json::parse(read_file(seq));
  } catch (const json::exception& e) {
    throw Error(seq.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("texture_size")) return size;
  const json& t = j["texture_size"];
  if (!t.is_array() || t.size() != 2 || !t[0].is_number_integer() || !t[1].is_number_integer() ||
      t[0].get<int>() < 16 || t[1].get<int>() < 16 || t[0].get<int>() > 16384 ||
      t[1].get<int>() > 16384)
    throw Error(seq.string() + ": \"texture_size\" must be [width, height], 16 to 16384 px");
  return {t[0].get<int>(), t[1].get<int>()};
}

}  // namespace hf
