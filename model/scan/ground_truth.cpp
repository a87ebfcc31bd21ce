// ground_truth/points.json (docs/scan-format.md): named and material points of the
// skin followed through every frame; null where a point is hidden.
#include "model/scan/ground_truth.h"

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/core/json_util.h"

namespace hf {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// [x, y] or [x, y, z] or null.
template <int N>
std::optional<Eigen::Matrix<float, N, 1>> point(const json& j, const fs::path& name,
                                                const std::string& where) {
  if (j.is_null()) return std::nullopt;
  if (!j.is_array() || j.size() != N)
    throw parse_error(
        name, 0,
        where + " must be null or a list of " + std::to_string(N) + " numbers; fix the file");
  Eigen::Matrix<float, N, 1> p;
  for (int k = 0; k < N; ++k) {
    double v = detail::finite_number(j[static_cast<size_t>(k)], name, where);
    if (std::abs(v) > 1e30) throw parse_error(name, 0, where + " is out of range; fix the file");
    p[k] = static_cast<float>(v);
  }
  return p;
}

}  // namespace

GroundTruthPoints read_ground_truth_points(const fs::path& path) {
  const std::string text = read_file(path);
  const json j = detail::parse_json(text, path);
  if (!j.is_object() || !j.contains("names") || !j["names"].is_array() || !j.contains("frames") ||
      !j["frames"].is_array())
    throw parse_error(path, 0,
                      "expected {\"names\": [...], \"frames\": [...]}; see the scan folder format");
  GroundTruthPoints gt;
  for (const json& n : j["names"]) {
    if (!n.is_string())
      throw parse_error(path, 0, "every entry of 'names' must be a string; fix the file");
    gt.names.push_back(n.get<std::string>());
  }
  const size_t np = gt.names.size();
  const json& frames = j["frames"];
  for (size_t f = 0; f < frames.size(); ++f) {
    const json& fr = frames[f];
    const std::string where = "frames[" + std::to_string(f) + "]";
    if (!fr.is_object())
      throw parse_error(path, 0, where + " must be an object {\"uv_px\", \"xyz\"}; fix the file");
    for (const char* key : {"uv_px", "xyz"})
      if (!fr.contains(key) || !fr[key].is_array() || fr[key].size() != np)
        throw parse_error(path, 0,
                          where + "." + key + " must be a list of " + std::to_string(np) +
                              " entries (one per name); fix the file");
    auto& uv = gt.uv_px.emplace_back();
    auto& xyz = gt.xyz.emplace_back();
    uv.reserve(np);
    xyz.reserve(np);
    for (size_t p = 0; p < np; ++p) {
      const std::string at = "[" + std::to_string(p) + "]";
      uv.push_back(point<2>(fr["uv_px"][p], path, where + ".uv_px" + at));
      xyz.push_back(point<3>(fr["xyz"][p], path, where + ".xyz" + at));
    }
  }
  return gt;
}

void write_ground_truth_points(const fs::path& path, const GroundTruthPoints& gt) {
  json frames = json::array();
  for (size_t f = 0; f < gt.uv_px.size(); ++f) {
    json uv = json::array(), xyz = json::array();
    for (const auto& p : gt.uv_px[f])
      uv.push_back(p ? json{detail::json_float(p->x()), detail::json_float(p->y())}
                     : json(nullptr));
    if (f < gt.xyz.size())
      for (const auto& p : gt.xyz[f])
        xyz.push_back(p ? json{detail::json_float(p->x()), detail::json_float(p->y()),
                               detail::json_float(p->z())}
                        : json(nullptr));
    frames.push_back({{"uv_px", std::move(uv)}, {"xyz", std::move(xyz)}});
  }
  json j = {{"names", gt.names}, {"frames", std::move(frames)}};
  // One line per frame keeps the file readable without indenting every number.
  std::string out = "{\n  \"names\": " + j["names"].dump() + ",\n  \"frames\": [\n";
  for (size_t f = 0; f < j["frames"].size(); ++f)
    out += "    " + j["frames"][f].dump() + (f + 1 < j["frames"].size() ? ",\n" : "\n");
  out += "  ]\n}\n";
  write_file_atomic(path, out);
}

}  // namespace hf
