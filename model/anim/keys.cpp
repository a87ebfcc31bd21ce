#include "model/anim/keys.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/core/json_util.h"
#include "model/pca/local_controls.h"
#include "model/synth/performance.h"

namespace hf::anim {
namespace {

using json = nlohmann::json;

constexpr const char* kPoseNames[kPoseChannels] = {"yaw", "pitch", "roll", "x", "y", "z"};

const char* interpolation_name(Interpolation i) {
  return i == Interpolation::Step ? "step" : i == Interpolation::Linear ? "linear" : "cubic";
}

// Fritsch-Carlson tangents (per second) at keys i and i + 1 of a cubic
// curve: the three-point slopes, zero at a local extremum or a flat
// interval, and scaled into the circle of radius 3 that keeps each interval
// monotone.
double secant(const std::vector<Key>& k, size_t i) {
  return (k[i + 1].v - k[i].v) / (k[i + 1].t - k[i].t);
}

double raw_tangent(const std::vector<Key>& k, size_t i) {
  const size_t n = k.size();
  if (i == 0) return secant(k, 0);
  if (i == n - 1) return secant(k, n - 2);
  const double a = secant(k, i - 1), b = secant(k, i);
  if (a == 0 || b == 0 || (a > 0) != (b > 0)) return 0.0;
  return 0.5 * (a + b);
}

// The limited tangent at key i: scaled by the limit of each interval it
// ends (the other end's tangent only shrinks too, so both stay in the circle).
double tangent(const std::vector<Key>& k, size_t i) {
  double m = raw_tangent(k, i);
  if (m == 0.0) return 0.0;     // also every tangent beside a flat interval
  auto limit = [&](size_t j) {  // the interval (j, j + 1)
    const double d = secant(k, j);
    const double alpha = raw_tangent(k, j) / d, beta = raw_tangent(k, j + 1) / d;
    const double r2 = alpha * alpha + beta * beta;
    if (r2 > 9.0) m *= 3.0 / std::sqrt(r2);
  };
  if (i > 0) limit(i - 1);
  if (i + 1 < k.size()) limit(i);
  return m;
}

}  // namespace

const char* pose_channel_name(PoseChannel c) { return kPoseNames[static_cast<int>(c)]; }

std::string target_name(const Target& t) {
  switch (t.kind) {
    case Target::Kind::Mode:
      return "mode " + std::to_string(t.index + 1);
    case Target::Kind::Pose:
      return kPoseNames[std::clamp(t.index, 0, kPoseChannels - 1)];
    case Target::Kind::Control:
      return "control " + std::to_string(t.index + 1);
  }
  return "?";
}

double Animation::duration() const {
  double d = 0.0;
  for (const Curve& c : curves)
    if (!c.keys.empty()) d = std::max(d, c.keys.back().t);
  return d;
}

const Curve* Animation::find(const Target& t) const {
  for (const Curve& c : curves)
    if (c.target == t) return &c;
  return nullptr;
}

Curve* Animation::find(const Target& t) {
  return const_cast<Curve*>(static_cast<const Animation*>(this)->find(t));
}

double evaluate(const Curve& c, double t) {
  const std::vector<Key>& k = c.keys;
  assert(!k.empty());
  if (t <= k.front().t) return k.front().v;
  if (t >= k.back().t) return k.back().v;
  // The interval [k[i].t, k[i+1].t) holding t.
  const size_t i =
      static_cast<size_t>(std::upper_bound(k.begin(), k.end(), t,
                                           [](double x, const Key& key) { return x < key.t; }) -
                          k.begin()) -
      1;
  const Key &a = k[i], &b = k[i + 1];
  const double h = b.t - a.t, s = (t - a.t) / h;
  switch (c.interpolation) {
    case Interpolation::Step:
      return a.v;
    case Interpolation::Linear:
      return a.v + s * (b.v - a.v);
    case Interpolation::Cubic:
      break;
  }
  const double m0 = tangent(k, i) * h, m1 = tangent(k, i + 1) * h;
  const double s2 = s * s, s3 = s2 * s;
  const double v = (2 * s3 - 3 * s2 + 1) * a.v + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * b.v +
                   (s3 - s2) * m1;
  // Keys a few ulps apart make the slopes overflow: then the straight line.
  if (!std::isfinite(v)) return a.v + s * (b.v - a.v);
  // Rounding can put v a few ulps outside [a.v, b.v].
  return std::clamp(v, std::min(a.v, b.v), std::max(a.v, b.v));
}

Sample evaluate(const Animation& a, double t, int modes, const pca::LocalControls* controls) {
  Sample s;
  s.modes = Eigen::VectorXf::Zero(modes);
  s.controls = Eigen::VectorXf::Zero(controls ? controls->num_controls() : controls_used(a));
  for (const Curve& c : a.curves) {
    if (c.keys.empty()) continue;
    const int i = c.target.index;
    if (c.target.kind == Target::Kind::Mode && i < modes)
      s.modes[i] = static_cast<float>(evaluate(c, t));
    else if (c.target.kind == Target::Kind::Pose)
      s.pose[i] = static_cast<float>(evaluate(c, t));
    else if (c.target.kind == Target::Kind::Control && i < s.controls.size())
      s.controls[i] = static_cast<float>(evaluate(c, t));
  }
  if (controls && s.controls.size() > 0) {
    const Eigen::VectorXf add = pca::mode_sd_from_controls(*controls, s.controls);
    const int n = std::min(modes, static_cast<int>(add.size()));
    s.modes.head(n) += add.head(n);
  }
  return s;
}

bool has_pose(const Animation& a) {
  return std::any_of(a.curves.begin(), a.curves.end(),
                     [](const Curve& c) { return c.target.kind == Target::Kind::Pose; });
}

bool has_controls(const Animation& a) {
  return std::any_of(a.curves.begin(), a.curves.end(),
                     [](const Curve& c) { return c.target.kind == Target::Kind::Control; });
}

int modes_used(const Animation& a) {
  int n = 0;
  for (const Curve& c : a.curves)
    if (c.target.kind == Target::Kind::Mode) n = std::max(n, c.target.index + 1);
  return n;
}

int controls_used(const Animation& a) {
  int n = 0;
  for (const Curve& c : a.curves)
    if (c.target.kind == Target::Kind::Control) n = std::max(n, c.target.index + 1);
  return n;
}

void check_controls(const Animation& a, const pca::LocalControls& controls,
                    const std::filesystem::path& name) {
  const int k = controls.num_controls();
  for (const Curve& c : a.curves) {
    if (c.target.kind != Target::Kind::Control) continue;
    const std::string curve =
        name.string() + ": the curve on \"control\": " + std::to_string(c.target.index);
    if (c.target.index >= k)
      throw Error(curve + ": this model has " + std::to_string(k) + " local controls (0 to " +
                  std::to_string(k - 1) + "); were the keys made for another model?");
    const std::string& model_name = controls.controls[c.target.index].name;
    if (!c.name.empty() && c.name != model_name)
      throw Error(curve + " is named \"" + c.name + "\" but this model's control " +
                  std::to_string(c.target.index) + " is \"" + model_name +
                  "\" (keys made for another model: fix the curve's \"control\" index, or "
                  "remove its \"name\" to take control " +
                  std::to_string(c.target.index) + " as it is)");
  }
}

void name_controls(Animation& a, const pca::LocalControls& controls) {
  for (Curve& c : a.curves)
    if (c.target.kind == Target::Kind::Control && c.target.index < controls.num_controls())
      c.name = controls.controls[c.target.index].name;
}

Eigen::Quaternionf pose_rotation(const std::array<float, kPoseChannels>& p) {
  return Eigen::Quaternionf(
      synth::pose_from(Eigen::Vector3f(p[0], p[1], p[2]), Eigen::Vector3f::Zero()).R);
}

int sample_count(const Animation& a) {
  const double frames = a.duration() * a.fps;
  return static_cast<int>(std::ceil(frames - 1e-6)) + 1;
}

int track_modes(const Animation& a, const pca::LocalControls* controls) {
  const int n = std::max(1, modes_used(a));
  return controls && has_controls(a) ? std::max(n, controls->num_controls()) : n;
}

gltf::ParamTrack sample_track(const Animation& a, int modes, const pca::LocalControls* controls) {
  if (has_controls(a) && !controls)
    throw Error(
        "the animation has curves on local controls: sampling it needs the model's controls "
        "(export it with its model)");
  const int n = sample_count(a);
  const bool pose = has_pose(a);
  gltf::ParamTrack track;
  track.units = gltf::ParamUnits::StdDev;
  track.params.resize(n, modes);
  if (pose) track.translation.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const double t = i == n - 1 ? a.duration() : i / a.fps;
    track.times.push_back(static_cast<float>(t));
    const Sample s = evaluate(a, t, modes, controls);
    track.params.row(i) = s.modes.transpose();
    if (pose) {
      track.rotation.push_back(pose_rotation(s.pose));
      track.translation.row(i) << s.pose[3], s.pose[4], s.pose[5];
    }
  }
  return track;
}

std::string keys_to_json(const Animation& a) {
  json j;
  j["format"] = "heightface-keys";
  j["version"] = 1;
  j["units"] = "sd";
  j["fps"] = a.fps;
  json curves = json::array();
  for (const Curve& c : a.curves) {
    json o;
    if (c.target.kind == Target::Kind::Mode)
      o["mode"] = c.target.index;
    else if (c.target.kind == Target::Kind::Pose)
      o["pose"] = kPoseNames[c.target.index];
    else
      o["control"] = c.target.index;
    if (!c.name.empty()) o["name"] = c.name;
    o["interpolation"] = interpolation_name(c.interpolation);
    json keys = json::array();
    for (const Key& k : c.keys) keys.push_back({k.t, k.v});
    o["keys"] = keys;
    curves.push_back(o);
  }
  j["curves"] = curves;
  if (!a.presets.empty()) {
    json presets = json::array();
    for (const Preset& p : a.presets) presets.push_back({{"name", p.name}, {"modes", p.modes}});
    j["presets"] = presets;
  }
  return j.dump(1) + "\n";
}

Animation parse_keys(std::string_view text, const std::filesystem::path& name) {
  const detail::StrictJson in(name);
  const json j = in.parse_object(text);
  in.only_keys(j, {"format", "version", "units", "fps", "curves", "presets"}, "");
  if (!in.is_string(j, "format", "heightface-keys"))
    in.fail("format", "expected \"heightface-keys\" (a keyframe file written by Heightface)");
  in.version(j, 1);
  if (!in.is_string(j, "units", "sd"))
    in.fail("units", "expected \"sd\" (mode values in standard deviations)");
  Animation a;
  if (!j.contains("fps")) in.fail("fps", "missing (the rate exports sample at, e.g. 30)");
  a.fps = in.number(j["fps"], "fps");
  if (!(a.fps > 0 && a.fps <= 1000)) in.fail("fps", "expected a rate in (0, 1000]");
  if (!j.contains("curves") || !j["curves"].is_array())
    in.fail("curves", "expected an array of curves");
  const json& curves = j["curves"];
  for (size_t ci = 0; ci < curves.size(); ++ci) {
    const std::string where = "curves[" + std::to_string(ci) + "]";
    const json& o = curves[ci];
    if (!o.is_object()) in.fail(where, "expected an object");
    in.only_keys(o, {"mode", "pose", "control", "name", "interpolation", "keys"}, where);
    Curve c;
    const int targets = o.contains("mode") + o.contains("pose") + o.contains("control");
    if (targets != 1) in.fail(where, "expected exactly one of \"mode\", \"pose\", \"control\"");
    if (o.contains("mode")) {
      c.target = {Target::Kind::Mode, in.index(o["mode"], where + ".mode")};
    } else if (o.contains("pose")) {
      const auto it = o["pose"].is_string()
                          ? std::find(std::begin(kPoseNames), std::end(kPoseNames),
                                      o["pose"].get<std::string>())
                          : std::end(kPoseNames);
      if (it == std::end(kPoseNames))
        in.fail(where + ".pose", "expected \"yaw\", \"pitch\", \"roll\", \"x\", \"y\" or \"z\"");
      c.target = {Target::Kind::Pose, static_cast<int>(it - std::begin(kPoseNames))};
    } else {
      c.target = {Target::Kind::Control, in.index(o["control"], where + ".control")};
    }
    if (o.contains("name")) {
      if (c.target.kind != Target::Kind::Control)
        in.fail(where + ".name", "only a control curve has a name (the control's, e.g. \"jaw\")");
      if (!o["name"].is_string() || o["name"].get<std::string>().empty())
        in.fail(where + ".name", "expected the control's name, a non-empty string");
      c.name = o["name"].get<std::string>();
    }
    if (a.find(c.target))
      in.fail(where, "a second curve on " + target_name(c.target) + " (one curve a target)");
    if (!o.contains("interpolation") || !o["interpolation"].is_string())
      in.fail(where + ".interpolation", "expected \"step\", \"linear\" or \"cubic\"");
    const std::string interp = o["interpolation"].get<std::string>();
    if (interp == "step")
      c.interpolation = Interpolation::Step;
    else if (interp == "linear")
      c.interpolation = Interpolation::Linear;
    else if (interp == "cubic")
      c.interpolation = Interpolation::Cubic;
    else
      in.fail(where + ".interpolation", "expected \"step\", \"linear\" or \"cubic\"");
    if (!o.contains("keys") || !o["keys"].is_array() || o["keys"].empty())
      in.fail(where + ".keys", "expected a non-empty array of [time, value] keys");
    for (size_t ki = 0; ki < o["keys"].size(); ++ki) {
      const std::string kw = where + ".keys[" + std::to_string(ki) + "]";
      const json& k = o["keys"][ki];
      if (!k.is_array() || k.size() != 2) in.fail(kw, "expected [time in seconds, value]");
      const Key key{in.number(k[0], kw + "[0]"), in.number(k[1], kw + "[1]")};
      if (key.t < 0 || key.t > 1e6) in.fail(kw + "[0]", "expected a time in [0, 1e6] seconds");
      if (!c.keys.empty() && !(key.t > c.keys.back().t))
        in.fail(kw + "[0]", "times must be strictly increasing");
      if (std::abs(key.v) > 1e6) in.fail(kw + "[1]", "expected a value within +-1e6");
      c.keys.push_back(key);
    }
    a.curves.push_back(std::move(c));
  }
  std::sort(a.curves.begin(), a.curves.end(),
            [](const Curve& x, const Curve& y) { return x.target < y.target; });
  if (j.contains("presets")) {
    if (!j["presets"].is_array()) in.fail("presets", "expected an array of presets");
    for (size_t pi = 0; pi < j["presets"].size(); ++pi) {
      const std::string where = "presets[" + std::to_string(pi) + "]";
      const json& o = j["presets"][pi];
      if (!o.is_object()) in.fail(where, "expected an object");
      in.only_keys(o, {"name", "modes"}, where);
      if (!o.contains("name") || !o["name"].is_string() || o["name"].get<std::string>().empty())
        in.fail(where + ".name", "expected a non-empty string");
      if (!o.contains("modes") || !o["modes"].is_array())
        in.fail(where + ".modes", "expected an array of mode values (sd)");
      Preset p;
      p.name = o["name"].get<std::string>();
      for (size_t k = 0; k < o["modes"].size(); ++k) {
        const double v = in.number(o["modes"][k], where + ".modes[" + std::to_string(k) + "]");
        if (std::abs(v) > 1e6)
          in.fail(where + ".modes[" + std::to_string(k) + "]", "expected a value within +-1e6");
        p.modes.push_back(static_cast<float>(v));
      }
      a.presets.push_back(std::move(p));
    }
  }
  return a;
}

Animation read_keys(const std::filesystem::path& path) { return parse_keys(read_file(path), path); }

void write_keys(const std::filesystem::path& path, const Animation& a) {
  write_file_atomic(path, keys_to_json(a));
}

std::string file_format(std::string_view text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("format") || !j["format"].is_string())
    return {};
  return j["format"].get<std::string>();
}

namespace {

gltf::ParamTrack track_or_keys(const std::filesystem::path& path, const pca::AppearanceModel* model,
                               const pca::LocalControls* controls) {
  const std::string text = read_file(path);
  if (file_format(text) != "heightface-keys") return gltf::parse_param_track(text, path);
  const Animation a = parse_keys(text, path);
  if (!has_controls(a)) return sample_track(a, track_modes(a, nullptr));
  if (!model)
    throw Error(path.string() +
                ": the keys drive local controls (\"control\" curves), which need the model "
                "they were made for: sample them with it (heightface-cli export MODEL "
                "--animation " +
                path.string() + ")");
  std::optional<pca::LocalControls> computed;
  if (!controls) controls = &computed.emplace(pca::compute_local_controls(*model));
  check_controls(a, *controls, path);
  return sample_track(a, track_modes(a, controls), controls);
}

}  // namespace

gltf::ParamTrack read_track_or_keys(const std::filesystem::path& path) {
  return track_or_keys(path, nullptr, nullptr);
}

gltf::ParamTrack read_track_or_keys(const std::filesystem::path& path,
                                    const pca::AppearanceModel& model,
                                    const pca::LocalControls* controls) {
  return track_or_keys(path, &model, controls);
}

std::vector<float> blend_toward(const std::vector<float>& from, const Preset& preset, float w) {
  std::vector<float> out(from);
  for (size_t k = 0; k < out.size(); ++k) {
    const float target = k < preset.modes.size() ? preset.modes[k] : 0.0f;
    out[k] += w * (target - out[k]);
  }
  return out;
}

}  // namespace hf::anim
