#include "model/gltf/param_track.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/core/json_util.h"

namespace hf::gltf {

using json = nlohmann::json;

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
  const detail::StrictJson in(name);
  const json j = in.parse_object(text);
  in.only_keys(j, {"format", "version", "units", "frames"}, "");
  if (!in.is_string(j, "format", "heightface-params"))
    in.fail("format", "expected \"heightface-params\" (a parameter track written by Heightface)");
  in.version(j, 1);
  ParamTrack t;
  if (j.contains("units")) {
    const std::string u = j["units"].is_string() ? j["units"].get<std::string>() : "";
    if (u == "sd")
      t.units = ParamUnits::StdDev;
    else if (u == "model")
      t.units = ParamUnits::Model;
    else
      in.fail("units", "expected \"sd\" or \"model\"");
  }
  if (!j.contains("frames") || !j["frames"].is_array() || j["frames"].empty())
    in.fail("frames", "expected a non-empty array of frames");
  const json& frames = j["frames"];
  const int N = static_cast<int>(frames.size());
  int P = -1;
  bool pose = false, scale = false, translation = false;
  for (int i = 0; i < N; ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    const json& f = frames[i];
    if (!f.is_object()) in.fail(where, "expected an object");
    in.only_keys(f, {"time", "params", "pose"}, where);
    if (!f.contains("time")) in.fail(where, "missing \"time\"");
    const double time = in.number(f["time"], where + ".time");
    if (time < 0 || (i > 0 && !(time > t.times.back())))
      in.fail(where + ".time", "times must be >= 0 and strictly increasing");
    t.times.push_back(static_cast<float>(time));
    if (!f.contains("params")) in.fail(where, "missing \"params\"");
    const std::vector<double> p = in.numbers(f["params"], 0, where + ".params");
    if (P < 0) {
      P = static_cast<int>(p.size());
      t.params.resize(N, P);
    } else if (static_cast<int>(p.size()) != P) {
      in.fail(where + ".params",
              "has " + std::to_string(p.size()) + " values, frame 0 has " + std::to_string(P));
    }
    for (int k = 0; k < P; ++k) t.params(i, k) = static_cast<float>(p[k]);
    if ((i == 0) ? false : (f.contains("pose") != pose))
      in.fail(where, "a pose must be in every frame or in none");
    if (f.contains("pose")) {
      const json& q = f["pose"];
      if (!q.is_object()) in.fail(where + ".pose", "expected an object");
      in.only_keys(q, {"rotation", "translation", "scale"}, where + ".pose");
      if (i == 0) {
        pose = true;
        translation = q.contains("translation");
        scale = q.contains("scale");
        if (translation) t.translation.resize(N, 3);
      }
      if (q.contains("translation") != translation || q.contains("scale") != scale)
        in.fail(where + ".pose", "the same pose keys must be in every frame");
      if (!q.contains("rotation")) in.fail(where + ".pose", "missing \"rotation\"");
      const auto r = in.numbers(q["rotation"], 4, where + ".pose.rotation");
      Eigen::Quaternionf rot(static_cast<float>(r[3]), static_cast<float>(r[0]),
                             static_cast<float>(r[1]), static_cast<float>(r[2]));
      if (std::abs(rot.norm() - 1.0f) > 1e-3f)
        in.fail(where + ".pose.rotation", "expected a unit quaternion [x, y, z, w]");
      t.rotation.push_back(rot.normalized());
      if (translation) {
        const auto tr = in.numbers(q["translation"], 3, where + ".pose.translation");
        t.translation.row(i) << static_cast<float>(tr[0]), static_cast<float>(tr[1]),
            static_cast<float>(tr[2]);
      }
      if (scale) {
        const double s = in.number(q["scale"], where + ".pose.scale");
        if (!(s > 0)) in.fail(where + ".pose.scale", "expected a positive scale");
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
