#include "model/gltf/param_track.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "model/core/atomic_file.h"
#include "model/core/error.h"

namespace hf::gltf {
namespace {

using json = nlohmann::json;

[[noreturn]] void fail(const std::filesystem::path& name, const std::string& where,
                       const std::string& what) {
  throw Error(name.string() + ": " + (where.empty() ? "" : where + ": ") + what);
}

void only_keys(const json& o, const std::set<std::string>& allowed,
               const std::filesystem::path& name, const std::string& where) {
  for (auto it = o.begin(); it != o.end(); ++it)
    if (!allowed.count(it.key())) fail(name, where, "unknown key \"" + it.key() + "\"");
}

double number(const json& v, const std::filesystem::path& name, const std::string& where) {
  if (!v.is_number()) fail(name, where, "expected a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(name, where, "expected a finite number");
  return x;
}

std::vector<double> numbers(const json& v, size_t n, const std::filesystem::path& name,
                            const std::string& where) {
  if (!v.is_array() || (n && v.size() != n))
    fail(name, where,
         n ? "expected an array of " + std::to_string(n) + " numbers"
           : "expected an array of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < v.size(); ++i)
    out.push_back(number(v[i], name, where + "[" + std::to_string(i) + "]"));
  return out;
}

}  // namespace

std::string param_track_to_json(const ParamTrack& t) {
  json j;
  j["format"] = "heightface-params";
  j["version"] = 1;
  j["units"] = t.units == ParamUnits::StdDev ? "sd" : "model";
  json frames = json::array();
  for (int i = 0; i < t.num_frames(); ++i) {
    json f;
    f["time"] = t.times[i];
    std::vector<float> p(t.params.cols());
    for (Eigen::Index k = 0; k < t.params.cols(); ++k) p[k] = t.params(i, k);
    f["params"] = p;
    if (t.has_pose()) {
      const auto& q = t.rotation[i];
      json pose = {{"rotation", {q.x(), q.y(), q.z(), q.w()}}};
      if (t.translation.rows())
        pose["translation"] = {t.translation(i, 0), t.translation(i, 1), t.translation(i, 2)};
      if (!t.scale.empty()) pose["scale"] = t.scale[i];
      f["pose"] = pose;
    }
    frames.push_back(f);
  }
  j["frames"] = frames;
  return j.dump(1);
}

ParamTrack parse_param_track(std::string_view text, const std::filesystem::path& name) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail(name, "", std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) fail(name, "", "expected a JSON object");
  only_keys(j, {"format", "version", "units", "frames"}, name, "");
  if (j.value("format", "") != "heightface-params")
    fail(name, "format",
         "expected \"heightface-params\" (a parameter track written by Heightface)");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    fail(name, "version", "this reader reads version 1");
  ParamTrack t;
  if (j.contains("units")) {
    const std::string u = j["units"].is_string() ? j["units"].get<std::string>() : "";
    if (u == "sd")
      t.units = ParamUnits::StdDev;
    else if (u == "model")
      t.units = ParamUnits::Model;
    else
      fail(name, "units", "expected \"sd\" or \"model\"");
  }
  if (!j.contains("frames") || !j["frames"].is_array() || j["frames"].empty())
    fail(name, "frames", "expected a non-empty array of frames");
  const json& frames = j["frames"];
  const int N = static_cast<int>(frames.size());
  int P = -1;
  bool pose = false, scale = false, translation = false;
  for (int i = 0; i < N; ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    const json& f = frames[i];
    if (!f.is_object()) fail(name, where, "expected an object");
    only_keys(f, {"time", "params", "pose"}, name, where);
    if (!f.contains("time")) fail(name, where, "missing \"time\"");
    const double time = number(f["time"], name, where + ".time");
    if (time < 0 || (i > 0 && !(time > t.times.back())))
      fail(name, where + ".time", "times must be >= 0 and strictly increasing");
    t.times.push_back(static_cast<float>(time));
    if (!f.contains("params")) fail(name, where, "missing \"params\"");
    const std::vector<double> p = numbers(f["params"], 0, name, where + ".params");
    if (P < 0) {
      P = static_cast<int>(p.size());
      t.params.resize(N, P);
    } else if (static_cast<int>(p.size()) != P) {
      fail(name, where + ".params",
           "has " + std::to_string(p.size()) + " values, frame 0 has " + std::to_string(P));
    }
    for (int k = 0; k < P; ++k) t.params(i, k) = static_cast<float>(p[k]);
    if ((i == 0) ? false : (f.contains("pose") != pose))
      fail(name, where, "a pose must be in every frame or in none");
    if (f.contains("pose")) {
      const json& q = f["pose"];
      if (!q.is_object()) fail(name, where + ".pose", "expected an object");
      only_keys(q, {"rotation", "translation", "scale"}, name, where + ".pose");
      if (i == 0) {
        pose = true;
        translation = q.contains("translation");
        scale = q.contains("scale");
        if (translation) t.translation.resize(N, 3);
      }
      if (q.contains("translation") != translation || q.contains("scale") != scale)
        fail(name, where + ".pose", "the same pose keys must be in every frame");
      if (!q.contains("rotation")) fail(name, where + ".pose", "missing \"rotation\"");
      const auto r = numbers(q["rotation"], 4, name, where + ".pose.rotation");
      Eigen::Quaternionf rot(static_cast<float>(r[3]), static_cast<float>(r[0]),
                             static_cast<float>(r[1]), static_cast<float>(r[2]));
      if (std::abs(rot.norm() - 1.0f) > 1e-3f)
        fail(name, where + ".pose.rotation", "expected a unit quaternion [x, y, z, w]");
      t.rotation.push_back(rot.normalized());
      if (translation) {
        const auto tr = numbers(q["translation"], 3, name, where + ".pose.translation");
        t.translation.row(i) << static_cast<float>(tr[0]), static_cast<float>(tr[1]),
            static_cast<float>(tr[2]);
      }
      if (scale) {
        const double s = number(q["scale"], name, where + ".pose.scale");
        if (!(s > 0)) fail(name, where + ".pose.scale", "expected a positive scale");
        t.scale.push_back(static_cast<float>(s));
      }
    }
  }
  return t;
}

ParamTrack read_param_track(const std::filesystem::path& path) {
  return parse_param_track(read_file(path), path);
}

void write_param_track(const std::filesystem::path& path, const ParamTrack& track) {
  write_file_atomic(path, param_track_to_json(track));
}

}  // namespace hf::gltf
