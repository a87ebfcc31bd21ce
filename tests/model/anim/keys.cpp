// model/anim: the keyframe file (round trip, strict reader), the three
// interpolations, the sampling that exports take, the key edits with undo
// and the recorder.
#include "model/anim/keys.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "model/anim/edit.h"
#include "model/core/error.h"
#include "model/pca/local_controls.h"
#include "tests/helpers.h"
#include "tests/model/gltf/test_model.h"

namespace {

using namespace hf::anim;

const char* kIssueExample = R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 30,
 "curves": [
   {"mode": 0, "interpolation": "cubic", "keys": [[0.0, 0.0], [0.5, 2.0], [1.0, -1.0]]},
   {"mode": 2, "interpolation": "linear", "keys": [[0.0, -1.0], [0.5, 1.0], [1.0, 1.0]]}
 ]})";

Target mode(int k) { return {Target::Kind::Mode, k}; }
Target control(int i) { return {Target::Kind::Control, i}; }

// Three controls the test knows: the modes turned by 30 degrees about the
// axis (1, 2, 2) / 3 (orthogonal, every entry non-zero).
hf::pca::LocalControls known_controls() {
  hf::pca::LocalControls c;
  c.rotation = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d(1, 2, 2) / 3.0).toRotationMatrix();
  for (const char* n : {"jaw", "lips", "brows"}) c.controls.emplace_back().name = n;
  return c;
}

std::string error_of(const std::string& text) {
  try {
    parse_keys(text, "k.json");
  } catch (const hf::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("keys: the issue's example reads, evaluates and round-trips", "[anim]") {
  const Animation a = parse_keys(kIssueExample, "k.json");
  REQUIRE(a.curves.size() == 2);
  CHECK(a.fps == 30);
  CHECK(a.duration() == 1.0);
  const Sample s = evaluate(a, 0.5, 4);
  CHECK(s.modes[0] == 2.0f);
  CHECK(s.modes[1] == 0.0f);  // no curve: 0
  CHECK(s.modes[2] == 1.0f);
  CHECK(s.modes[3] == 0.0f);
  CHECK(evaluate(a, 0.25, 3).modes[2] == Approx(0.0f).margin(1e-6));  // linear midpoint
  CHECK(evaluate(a, -1.0, 1).modes[0] == 0.0f);                       // holds the first value
  CHECK(evaluate(a, 9.0, 1).modes[0] == -1.0f);                       // and the last

  Animation b = a;
  b.curves.push_back({{Target::Kind::Pose, static_cast<int>(PoseChannel::Yaw)},
                      Interpolation::Step,
                      {{0.25, 10.0}, {2.5, -5.0}},
                      {}});
  b.presets.push_back({"smile", {1.5f, -0.25f}});
  hf::test::TempDir dir("keys");
  write_keys(dir / "k.json", b);
  CHECK(read_keys(dir / "k.json") == b);
  CHECK(file_format(keys_to_json(b)) == "heightface-keys");
  CHECK(file_format("{\"format\": \"heightface-params\"}") == "heightface-params");
  CHECK(file_format("not json").empty());
}

TEST_CASE("keys: a control curve adds rotation x value to the modes and round-trips its name",
          "[anim]") {
  const Animation a = parse_keys(
      R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 10, "curves": [
    {"control": 1, "name": "lips", "interpolation": "linear", "keys": [[0.0, 0.0], [1.0, 2.0]]},
    {"mode": 0, "interpolation": "linear", "keys": [[0.0, 1.0], [1.0, -1.0]]}]})",
      "k.json");
  REQUIRE(a.curves.size() == 2);
  CHECK(a.curves[1].target == control(1));  // sorted: modes first
  CHECK(a.curves[1].name == "lips");
  CHECK(has_controls(a));
  CHECK(controls_used(a) == 2);
  const hf::pca::LocalControls lc = known_controls();
  const Eigen::Vector3f r1 = lc.rotation.col(1).cast<float>();

  // The control alone at a key: exactly rotation.col(1) x value, in mode sd.
  Animation only = a;
  only.curves.erase(only.curves.begin());
  const Sample s = evaluate(only, 1.0, 3, &lc);
  CHECK(s.controls[1] == 2.0f);
  CHECK(s.controls[0] == 0.0f);
  for (int k = 0; k < 3; ++k) CHECK(s.modes[k] == Approx(2.0f * r1[k]).margin(1e-6));
  // With the mode curve, both add; without the controls the modes are the mode curves.
  const Sample both = evaluate(a, 1.0, 3, &lc);
  CHECK(both.modes[0] == Approx(-1.0f + 2.0f * r1[0]).margin(1e-6));
  CHECK(both.modes[2] == Approx(2.0f * r1[2]).margin(1e-6));
  const Sample plain = evaluate(a, 0.5, 3);
  CHECK(plain.modes[0] == 0.0f);
  CHECK(plain.modes[1] == 0.0f);
  CHECK(plain.controls.size() == 2);
  CHECK(plain.controls[1] == Approx(1.0f));
  // Fewer modes than controls: the rows beyond are dropped.
  CHECK(evaluate(only, 1.0, 1, &lc).modes.size() == 1);

  // Sampling: every mode (K columns), the sum at every sample.
  CHECK_THROWS_WITH(sample_track(a, 3), Catch::Contains("local controls"));
  CHECK(track_modes(a, &lc) == 3);
  CHECK(track_modes(a, nullptr) == 1);
  const hf::gltf::ParamTrack t = sample_track(a, track_modes(a, &lc), &lc);
  REQUIRE(t.num_frames() == 11);
  for (int f = 0; f <= 10; ++f) {
    const float v = 0.2f * f, m0 = 1.0f - 0.2f * f;
    CHECK(t.params(f, 0) == Approx(m0 + v * r1[0]).margin(1e-5));
    CHECK(t.params(f, 1) == Approx(v * r1[1]).margin(1e-5));
    CHECK(t.params(f, 2) == Approx(v * r1[2]).margin(1e-5));
  }

  // The names: checked against the model's, written back, filled in.
  CHECK_NOTHROW(check_controls(a, lc, "k.json"));
  hf::pca::LocalControls other = lc;
  other.controls[1].name = "jaw 2";
  CHECK_THROWS_WITH(check_controls(a, other, "k.json"),
                    Catch::Contains("k.json: the curve on \"control\": 1 is named \"lips\"") &&
                        Catch::Contains("\"jaw 2\""));
  Animation far = a;
  far.curves[1].target = control(3);
  CHECK_THROWS_WITH(check_controls(far, lc, "k.json"),
                    Catch::Contains("\"control\": 3: this model has 3 local controls"));
  CHECK(parse_keys(keys_to_json(a), "again.json") == a);
  Animation unnamed = a;
  unnamed.curves[1].name.clear();
  CHECK_NOTHROW(check_controls(unnamed, other, "k.json"));  // no name: not checked
  CHECK(keys_to_json(unnamed).find("\"name\"") == std::string::npos);
  name_controls(unnamed, lc);
  CHECK(unnamed == a);
}

TEST_CASE("keys: a file with control curves is sampled through its model's controls", "[anim]") {
  hf::test::TempDir dir("keys_controls");
  const hf::pca::AppearanceModel model = hf::test::make_model();
  const hf::pca::LocalControls lc = hf::pca::compute_local_controls(model);
  REQUIRE(lc.num_controls() == 3);
  Animation a;
  a.fps = 4;
  a.curves.push_back({control(2), Interpolation::Cubic, {{0.0, 0.0}, {1.0, 1.5}}, ""});
  name_controls(a, lc);
  write_keys(dir / "k.json", a);
  CHECK_THROWS_WITH(read_track_or_keys(dir / "k.json"),
                    Catch::Contains("k.json") && Catch::Contains("need the model"));
  const hf::gltf::ParamTrack t = read_track_or_keys(dir / "k.json", model);
  REQUIRE(t.num_frames() == 5);
  REQUIRE(t.params.cols() == 3);
  for (int k = 0; k < 3; ++k) CHECK(t.params(4, k) == Approx(1.5 * lc.rotation(k, 2)).margin(1e-5));
  a.curves[0].name = "forehead 9";
  write_keys(dir / "k.json", a);
  CHECK_THROWS_WITH(read_track_or_keys(dir / "k.json", model),
                    Catch::Contains("is named \"forehead 9\"") &&
                        Catch::Contains("\"" + lc.controls[2].name + "\""));
  // Mode curves only: the model's controls are not needed.
  a.curves[0].target = mode(1);
  a.curves[0].name.clear();
  write_keys(dir / "k.json", a);
  CHECK(read_track_or_keys(dir / "k.json").params.cols() == 2);
}

TEST_CASE("keys: every interpolation passes through its keys exactly", "[anim]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dv(-3, 3), dt(0.01, 0.7);
  for (Interpolation i : {Interpolation::Step, Interpolation::Linear, Interpolation::Cubic}) {
    Curve c;
    c.interpolation = i;
    double t = 0.0;
    for (int k = 0; k < 40; ++k, t += dt(rng)) c.keys.push_back({t, dv(rng)});
    for (const Key& k : c.keys) CHECK(evaluate(c, k.t) == k.v);
  }
}

TEST_CASE("keys: step holds and linear interpolates between keys", "[anim]") {
  Curve c{mode(0), Interpolation::Step, {{0.0, 1.0}, {1.0, 3.0}}, {}};
  CHECK(evaluate(c, 0.999) == 1.0);
  c.interpolation = Interpolation::Linear;
  CHECK(evaluate(c, 0.25) == Approx(1.5));
}

TEST_CASE("keys: the cubic never leaves the range of its neighbouring keys", "[anim]") {
  int checked = 0;
  for (unsigned seed = 1; seed <= 200; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> dv(-3, 3), dt(0.001, 1.0);
    std::bernoulli_distribution flat(0.15);
    Curve c;
    c.interpolation = Interpolation::Cubic;
    double t = 0.0;
    for (int k = 0; k < 12; ++k, t += dt(rng))
      c.keys.push_back({t, flat(rng) && k ? c.keys.back().v : dv(rng)});
    for (size_t k = 0; k + 1 < c.keys.size(); ++k) {
      const Key &a = c.keys[k], &b = c.keys[k + 1];
      double prev = a.v;
      for (int s = 1; s < 50; ++s) {
        const double v = evaluate(c, a.t + (b.t - a.t) * s / 50.0);
        REQUIRE(v >= std::min(a.v, b.v));
        REQUIRE(v <= std::max(a.v, b.v));
        // Monotone between the keys, not only bounded.
        REQUIRE((b.v >= a.v ? v >= prev - 1e-12 : v <= prev + 1e-12));
        prev = v;
        ++checked;
      }
    }
  }
  CHECK(checked == 200 * 11 * 49);
  // Keys a denormal apart (slopes overflow to infinity) stay in range too.
  const Curve tiny{mode(0), Interpolation::Cubic, {{0.0, -1e6}, {1e-310, 1e6}, {1.0, 0.0}}, {}};
  for (double t : {0.3e-310, 0.5, 0.999}) {
    const double v = evaluate(tiny, t);
    CHECK(v >= -1e6);
    CHECK(v <= 1e6);
  }
  // And it is smooth, not linear: the issue example's cubic between 0 and
  // 0.5 eases in (Fritsch-Carlson: tangent 0 at the maximum 2.0).
  const Animation a = parse_keys(kIssueExample, "k.json");
  CHECK(evaluate(a.curves[0], 0.45) > 0.9 * 2.0);
  CHECK(evaluate(a.curves[0], 0.45) < 2.0);
}

TEST_CASE("keys: sampling for export gives duration x fps + 1 samples ending on the last key",
          "[anim]") {
  Animation a = parse_keys(kIssueExample, "k.json");
  {
    const hf::gltf::ParamTrack t = sample_track(a, 3);
    CHECK(t.num_frames() == 31);
    CHECK(t.times.back() == 1.0f);
    CHECK(t.params(15, 0) == 2.0f);
    CHECK(t.params(15, 2) == 1.0f);
    CHECK(!t.has_pose());
  }
  a.curves[0].keys.back().t = 1.01;  // not a whole number of frames: one more, ending on 1.01
  CHECK(sample_count(a) == 32);
  CHECK(sample_track(a, 1).times.back() == 1.01f);
  a.curves.push_back({{Target::Kind::Pose, static_cast<int>(PoseChannel::Yaw)},
                      Interpolation::Linear,
                      {{0.0, 0.0}, {1.0, 90.0}},
                      {}});
  const hf::gltf::ParamTrack p = sample_track(a, 1);
  REQUIRE(p.has_pose());
  // Yaw 90 degrees at 1 s: about +y, x -> -z.
  const Eigen::Vector3f x = p.rotation[30] * Eigen::Vector3f::UnitX();
  CHECK(x.z() == Approx(-1.0f).margin(1e-5));
}

TEST_CASE("keys: the reader names the key path of what is wrong", "[anim]") {
  auto with = [](const std::string& curve) {
    return std::string(
               R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 30, "curves": [)") +
           curve + "]}";
  };
  CHECK_THAT(error_of(R"({"format": "heightface-params"})"), Catch::Contains("format"));
  CHECK_THAT(
      error_of(
          R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 30, "curves": [], "extra": 1})"),
      Catch::Contains("k.json: extra: unknown key"));
  CHECK_THAT(
      error_of(
          R"({"format": "heightface-keys", "version": 2, "units": "sd", "fps": 30, "curves": []})"),
      Catch::Contains("version"));
  CHECK_THAT(
      error_of(
          R"({"format": "heightface-keys", "version": 1, "units": "model", "fps": 30, "curves": []})"),
      Catch::Contains("units"));
  CHECK_THAT(
      error_of(
          R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 0, "curves": []})"),
      Catch::Contains("fps"));
  CHECK_THAT(
      error_of(with(R"({"mode": 0, "interpolation": "cubic", "keys": [[0, 0]], "tangent": 1})")),
      Catch::Contains("curves[0].tangent: unknown key"));
  CHECK_THAT(error_of(with(R"({"mode": 0, "interpolation": "cubic", "keys": [[0, 0], [0, 1]]})")),
             Catch::Contains("curves[0].keys[1][0]: times must be strictly increasing"));
  CHECK_THAT(error_of(with(R"({"mode": 0, "interpolation": "cubic", "keys": [[-1, 0]]})")),
             Catch::Contains("curves[0].keys[0][0]"));
  CHECK_THAT(error_of(with(R"({"mode": 0, "interpolation": "smooth", "keys": [[0, 0]]})")),
             Catch::Contains("curves[0].interpolation"));
  CHECK_THAT(error_of(with(R"({"mode": -1, "interpolation": "step", "keys": [[0, 0]]})")),
             Catch::Contains("curves[0].mode"));
  CHECK_THAT(error_of(with(R"({"mode": 0, "interpolation": "step", "keys": []})")),
             Catch::Contains("curves[0].keys"));
  CHECK_THAT(error_of(with(R"({"mode": 0, "interpolation": "step", "keys": [[0, "a"]]})")),
             Catch::Contains("curves[0].keys[0][1]: expected a number"));
  CHECK_THAT(
      error_of(with(R"({"mode": 0, "pose": "yaw", "interpolation": "step", "keys": [[0, 0]]})")),
      Catch::Contains("curves[0]: expected exactly one"));
  CHECK_THAT(error_of(with(R"({"pose": "tilt", "interpolation": "step", "keys": [[0, 0]]})")),
             Catch::Contains("curves[0].pose"));
  CHECK_THAT(error_of(with(R"({"control": -1, "interpolation": "step", "keys": [[0, 0]]})")),
             Catch::Contains("curves[0].control"));
  CHECK_THAT(
      error_of(with(R"({"mode": 0, "name": "jaw", "interpolation": "step", "keys": [[0, 0]]})")),
      Catch::Contains("curves[0].name: only a control curve has a name"));
  CHECK_THAT(
      error_of(with(R"({"control": 0, "name": 3, "interpolation": "step", "keys": [[0, 0]]})")),
      Catch::Contains("curves[0].name: expected the control's name"));
  CHECK_THAT(
      error_of(with(
          R"({"control": 1, "interpolation": "step", "keys": [[0, 0]]}, {"control": 1, "interpolation": "step", "keys": [[0, 0]]})")),
      Catch::Contains("curves[1]: a second curve on control 2"));
  CHECK_THAT(
      error_of(with(
          R"({"mode": 1, "interpolation": "step", "keys": [[0, 0]]}, {"mode": 1, "interpolation": "step", "keys": [[0, 0]]})")),
      Catch::Contains("curves[1]: a second curve on mode 2"));
  CHECK_THAT(
      error_of(
          R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 30, "curves": [], "presets": [{"name": "a", "modes": [1], "pose": 0}]})"),
      Catch::Contains("presets[0].pose: unknown key"));
  CHECK_THAT(error_of("[1"), Catch::Contains("invalid JSON"));
}

TEST_CASE("keys: set, delete, move and copy keys, each undone and redone", "[anim]") {
  KeyEditor e;
  e.set_keys({{mode(0), 1.0}, {mode(3), -2.0}}, 0.5);
  e.set_key(mode(0), 1.5, 2.0);
  e.set_key(mode(0), 1.5 + kTimeEpsilon / 2, 2.5);  // the same key: its value replaced
  REQUIRE(e.animation().find(mode(0))->keys.size() == 2);
  CHECK(e.animation().find(mode(0))->keys[1].v == 2.5);
  CHECK(e.copy_keys(0.5, 3.0) == 2);
  CHECK(e.animation().duration() == 3.0);
  CHECK(e.move_key(mode(3), 3.0, 2.0));
  CHECK(!e.move_key(mode(3), 9.0, 2.0));
  CHECK(e.delete_key(mode(3), 0.5));
  CHECK(e.delete_key(mode(3), 2.0));
  CHECK(e.animation().find(mode(3)) == nullptr);  // its last key gone: the curve too
  e.set_interpolation(mode(0), Interpolation::Step);
  const Animation end = e.animation();
  int undos = 0;
  while (e.can_undo()) {
    e.undo();
    ++undos;
  }
  CHECK(undos == 8);  // the failed move recorded none
  CHECK(e.animation() == Animation{});
  while (e.can_redo()) e.redo();
  CHECK(e.animation() == end);
  e.undo();
  e.set_key(mode(1), 0.0, 1.0);  // a new edit drops the redo
  CHECK(!e.can_redo());
  const int v = e.version();
  e.set_interpolation(mode(7), Interpolation::Linear);  // changes nothing: no step
  CHECK(e.version() == v);
}

TEST_CASE("keys: transport plays, loops and stops", "[anim]") {
  Transport tr;
  tr.playing = true;
  tr.speed = 2.0;
  tr.advance(0.75, 1.0);
  CHECK(tr.time == Approx(0.5));
  tr.loop = false;
  tr.advance(1.0, 1.0);
  CHECK(tr.time == 1.0);
  CHECK(!tr.playing);
}

TEST_CASE("keys: recording a scripted slider drag yields keys within the tolerance", "[anim]") {
  // A drag at 60 frames a second over 4 s: up to +2 sd, a hold, down to
  // -1.5 sd with a jitter of the hand, and back to 0.5.
  auto drag = [](double t) {
    if (t < 1.0) return 2.0 * std::sin(0.5 * M_PI * t);
    if (t < 1.5) return 2.0;
    if (t < 3.0) return 2.0 - 3.5 * (t - 1.5) / 1.5 + 0.05 * std::sin(40 * t);
    return -1.5 + 2.0 * (t - 3.0);
  };
  KeyEditor e;
  e.set_key(mode(2), 0.0, 1.0);  // another curve the take leaves alone
  e.set_key(mode(1), 5.0, 0.7);  // a key outside the take, kept
  Recorder r;
  r.start();
  std::vector<Key> samples;
  for (int f = 0; f <= 240; ++f) {
    const double t = f / 60.0;
    r.sample(mode(1), t, drag(t));
    samples.push_back({t, drag(t)});
  }
  const int keys = r.stop(e);
  const Curve& c = *e.animation().find(mode(1));
  CHECK(keys < 60);  // simplified: 241 samples to fewer than a quarter
  CHECK(keys > 4);
  CHECK(c.keys.size() == static_cast<size_t>(keys) + 1);
  CHECK(c.keys.back().t == 5.0);
  double worst = 0.0;
  for (const Key& s : samples) worst = std::max(worst, std::abs(evaluate(c, s.t) - s.v));
  CHECK(worst <= r.tolerance);
  CHECK(e.animation().find(mode(2))->keys.size() == 1);
  // One undo takes the whole take back.
  e.undo();
  CHECK(e.animation().find(mode(1))->keys.size() == 1);
  // And for linear keys too.
  for (Interpolation i : {Interpolation::Linear, Interpolation::Step}) {
    const std::vector<Key> k = simplify(samples, 0.02, i);
    double w = 0.0;
    Curve lc{mode(0), i, k, {}};
    for (const Key& s : samples) w = std::max(w, std::abs(evaluate(lc, s.t) - s.v));
    CHECK(w <= 0.02);
  }
}

TEST_CASE("keys: blending toward a preset", "[anim]") {
  const Preset p{"smile", {2.0f}};
  const std::vector<float> b = blend_toward({0.0f, 1.0f}, p, 0.25f);
  CHECK(b[0] == Approx(0.5f));
  CHECK(b[1] == Approx(0.75f));  // a mode the preset lacks goes toward 0
  CHECK(blend_toward({0.0f, 1.0f}, p, 1.0f) == std::vector<float>{2.0f, 0.0f});
}
