// heightface-cli export on a hand-built model folder: glTF (validated), per-frame
// meshes, landmark files, and usage errors.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "model/core/atomic_file.h"
#include "model/gltf/gltf_io.h"
#include "model/pca/model_io.h"
#include "model/scan/landmarks.h"
#include "model/scan/mesh_io.h"
#include "model/track/tracks.h"
#include "tests/app/cli_run.h"
#include "tests/helpers.h"
#include "tests/model/gltf/node_tools.h"
#include "tests/model/gltf/test_model.h"

namespace {

using Run = hf::test::CliRun;
using hf::test::run_cli;

nlohmann::json last_json(const std::string& out) {
  return nlohmann::json::parse(out.substr(out.find('{')));
}

}  // namespace

TEST_CASE("cli export: a model folder becomes a validated, animated .glb", "[cli][export]") {
  hf::test::TempDir dir("cli_export");
  hf::pca::save_model(dir / "model", hf::test::make_model());
  const std::string q = hf::test::shell_quote(dir.path().string());
  const Run r = run_cli("--json --quiet export " + q + "/model -o " + q + "/face.glb --lod 6");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const auto j = last_json(r.out);
  CHECK(j["targets"] == 3);
  CHECK(j["modes"] == 3);
  CHECK(j["lod"] == 6);
  CHECK(j["animation_frames"] == 20);
  CHECK(j["duration_s"].get<double>() == Approx(19 / 25.0));
  CHECK(j["linear_vs_exact_max_mm"].get<double>() < 0.5);
  CHECK(j["bytes"].get<std::uintmax_t>() == std::filesystem::file_size(dir / "face.glb"));
  if (hf::test::node_tools_ready(dir.path())) {
    const auto v = hf::test::run_node("validate.mjs", dir / "face.glb", dir / "v.log");
    INFO(v.output);
    CHECK(v.status == 0);
  }
}

TEST_CASE("cli export: .gltf with separate files, quantized, colour morphs, two modes",
          "[cli][export]") {
  hf::test::TempDir dir("cli_export");
  hf::pca::save_model(dir / "model", hf::test::make_model());
  const std::string q = hf::test::shell_quote(dir.path().string());
  const Run r =
      run_cli("--json --quiet export " + q + "/model -o " + q +
              "/out/face.gltf --lod 4 --modes 2 --quantize --color-morphs --split-signed");
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(last_json(r.out)["targets"] == 4);
  CHECK(std::filesystem::exists(dir / "out" / "face.bin"));
  CHECK(std::filesystem::exists(dir / "out" / "face_basecolor.png"));
  const auto g = nlohmann::json::parse(hf::read_file(dir / "out" / "face.gltf"));
  CHECK(g["extensionsRequired"][0] == "KHR_mesh_quantization");
  CHECK(g["meshes"][0]["extras"]["targetNames"][1] == "mode_1-");
}

TEST_CASE("cli export: --compress writes a smaller EXT_meshopt_compression file that reads back",
          "[cli][export]") {
  hf::test::TempDir dir("cli_export");
  hf::pca::save_model(dir / "model", hf::test::make_model());
  const std::string q = hf::test::shell_quote(dir.path().string());
  Run r =
      run_cli("--json --quiet export " + q + "/model -o " + q + "/plain.glb --lod 8 --quantize");
  REQUIRE(r.status == 0);
  r = run_cli("--json --quiet export " + q + "/model -o " + q +
              "/small.glb --lod 8 --quantize --compress");
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(last_json(r.out)["compressed"] == true);
  CHECK(std::filesystem::file_size(dir / "small.glb") <
        0.8 * std::filesystem::file_size(dir / "plain.glb"));
  const hf::gltf::Asset a = hf::gltf::read_gltf(dir / "plain.glb");
  const hf::gltf::Asset b = hf::gltf::read_gltf(dir / "small.glb");
  REQUIRE(a.mesh.num_vertices() == b.mesh.num_vertices());
  CHECK(a.mesh.positions == b.mesh.positions);  // meshopt is lossless
}

TEST_CASE("cli export: per-frame meshes are the exactly regenerated, posed frames",
          "[cli][export]") {
  hf::test::TempDir dir("cli_export");
  const hf::pca::AppearanceModel model = hf::test::make_model();
  hf::pca::save_model(dir / "model", model);
  const std::string q = hf::test::shell_quote(dir.path().string());
  Run r = run_cli("--quiet export " + q + "/model -o " + q + "/frames --meshes obj --lod 3");
  INFO(r.out);
  REQUIRE(r.status == 0);
  r = run_cli("--quiet export " + q + "/model -o " + q + "/ply --meshes ply --lod 3 --model-space");
  REQUIRE(r.status == 0);
  CHECK(std::filesystem::exists(dir / "frames" / "texture.png"));
  const hf::Mesh posed = hf::read_obj(dir / "frames" / "frame_0004.obj").mesh;
  const hf::Mesh local = hf::read_ply(dir / "ply" / "frame_0004.ply");
  CHECK(posed.num_faces() == 2 * 16 * 9);
  REQUIRE(local.num_vertices() == posed.num_vertices());
  // Frame 4 of the model: pose R = rot_y(0.1 sin 0.8), t = (2, 0, -2) mm.
  const hf::pca::Pose& pose = model.frames[4].pose;
  CHECK((pose.apply(local.V) - posed.V).cwiseAbs().maxCoeff() < 1e-3f);
  CHECK((local.V - posed.V).cwiseAbs().maxCoeff() > 1.0f);
  // Every frame is written.
  CHECK(hf::read_ply(dir / "ply" / "frame_0019.ply").num_faces() == 2 * 16 * 9);
}

TEST_CASE("cli export: tracked landmarks as .pts and JSON", "[cli][export]") {
  hf::test::TempDir dir("cli_export");
  hf::track::Tracks t;
  t.num_frames = 2;
  t.image_width = t.image_height = 256;
  hf::track::Track tr;
  tr.name = "nose";
  tr.px = {{10.0f, 20.0f}, {11.0f, 21.0f}};
  tr.confidence = {1.0f, 0.9f};
  t.tracks.push_back(tr);
  hf::track::write_tracks(dir / "tracks.json", t);
  const std::string q = hf::test::shell_quote(dir.path().string());
  const Run r = run_cli("--quiet export --tracks " + q + "/tracks.json -o " + q + "/lm");
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(hf::read_landmarks(dir / "lm" / "frame_0001.pts").landmarks[0].px.x() == Approx(11.0f));
  CHECK(hf::read_landmarks(dir / "lm" / "frame_0001.json").landmarks[0].name == "nose");
}

TEST_CASE("cli export: bad usage exits 2, a missing model exits 1", "[cli][export]") {
  hf::test::TempDir dir("cli_export");
  const std::string q = hf::test::shell_quote(dir.path().string());
  CHECK(run_cli("export " + q + " -o " + q + "/x.glb --lod 0").status == 2);
  CHECK(run_cli("export " + q + "/nope -o " + q + "/x.glb --meshes fbx").status == 2);
  CHECK(run_cli("export " + q).status == 2);
  const Run r = run_cli("export " + q + "/nope -o " + q + "/x.glb");
  CHECK(r.status == 1);
}

TEST_CASE("cli export: a keyframe file drives the glb's animation and one mesh per sample",
          "[cli][export][anim]") {
  hf::test::TempDir dir("cli_export");
  hf::pca::save_model(dir / "model", hf::test::make_model());
  const std::string q = hf::test::shell_quote(dir.path().string());
  // 1.2 s at 10 fps: 13 samples; at 0.5 s (sample 5) mode 0 is at its key, 2 sd.
  dir.write("keys.json", R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 10,
    "curves": [{"mode": 0, "interpolation": "cubic", "keys": [[0.0, 0.0], [0.5, 2.0], [1.2, -1.0]]},
               {"mode": 2, "interpolation": "step", "keys": [[0.0, -1.0], [0.6, 1.0]]},
               {"pose": "yaw", "interpolation": "linear", "keys": [[0.0, 0.0], [1.0, 10.0]]}]})");
  Run r = run_cli("--json --quiet export " + q + "/model -o " + q +
                  "/face.glb --lod 4 --animation " + q + "/keys.json");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const auto j = last_json(r.out);
  CHECK(j["animation_frames"] == 13);
  CHECK(j["duration_s"].get<double>() == Approx(1.2).epsilon(1e-6));
  const hf::gltf::Asset asset = hf::gltf::read_gltf(dir / "face.glb");
  REQUIRE(asset.animations.size() == 1);
  CHECK(asset.animations[0].duration() == Approx(1.2).epsilon(1e-6));
  if (hf::test::node_tools_ready(dir.path())) {
    const auto v = hf::test::run_node("validate.mjs", dir / "face.glb", dir / "v.log");
    INFO(v.output);
    CHECK(v.status == 0);
  }

  r = run_cli("--quiet export " + q + "/model -o " + q +
              "/frames --meshes ply --lod 3 --model-space --animation " + q + "/keys.json");
  REQUIRE(r.status == 0);
  int meshes = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "frames"))
    meshes += e.path().extension() == ".ply";
  CHECK(meshes == 13);  // duration x fps + 1
  // Sample 5 is the face at the keys' values then: mode 0 = 2 sd, mode 2 = -1 sd.
  dir.write("at05.json", R"({"format": "heightface-params", "version": 1, "units": "sd",
    "frames": [{"time": 0, "params": [2.0, 0.0, -1.0]}]})");
  r = run_cli("--quiet export " + q + "/model -o " + q +
              "/one --meshes ply --lod 3 --model-space --animation " + q + "/at05.json");
  REQUIRE(r.status == 0);
  const hf::Mesh a = hf::read_ply(dir / "frames" / "frame_0005.ply");
  const hf::Mesh b = hf::read_ply(dir / "one" / "frame_0000.ply");
  REQUIRE(a.num_vertices() == b.num_vertices());
  CHECK((a.V - b.V).cwiseAbs().maxCoeff() < 1e-4f);
  CHECK((a.V - hf::read_ply(dir / "frames" / "frame_0004.ply").V).cwiseAbs().maxCoeff() > 1e-3f);
  // A bad keys file is refused naming the key path.
  dir.write("bad.json", R"({"format": "heightface-keys", "version": 1, "units": "sd", "fps": 10,
    "curves": [{"mode": 0, "interpolation": "cubic", "keys": [[0.5, 0.0], [0.5, 2.0]]}]})");
  r = run_cli("--quiet export " + q + "/model -o " + q + "/bad.glb --animation " + q + "/bad.json");
  CHECK(r.status == 1);
  CHECK(r.out.find("curves[0].keys[1][0]: times must be strictly increasing") != std::string::npos);
}

TEST_CASE("cli regen: a model folder's frame is exactly the mesh export --meshes writes",
          "[cli][export][regen]") {
  hf::test::TempDir dir("cli_regen");
  hf::pca::save_model(dir / "model", hf::test::make_model());
  const std::string q = hf::test::shell_quote(dir.path().string());
  for (const std::string fmt : {"obj", "ply"}) {
    INFO(fmt);
    const Run all = run_cli("--quiet export " + q + "/model -o " + q + "/all_" + fmt +
                            " --meshes " + fmt + " --lod 4 --modes 2");
    INFO(all.out);
    REQUIRE(all.status == 0);
    const std::string name = "frame_0003." + fmt;
    const Run one = run_cli("--json --quiet regen " + q + "/model --frame 3 --lod 4 --modes 2 -o " +
                            q + "/one_" + fmt + "/" + name);
    INFO(one.out);
    REQUIRE(one.status == 0);
    CHECK(last_json(one.out)["frame"] == 3);
    const std::string exported = hf::read_file(dir / ("all_" + fmt) / name);
    CHECK(exported.size() > 1000);
    CHECK(hf::read_file(dir / ("one_" + fmt) / name) == exported);
    if (fmt == "obj")
      CHECK(hf::read_file(dir / "one_obj" / "texture.png") ==
            hf::read_file(dir / "all_obj" / "texture.png"));
    // Another frame is another mesh.
    CHECK(hf::read_file(dir / ("all_" + fmt) / ("frame_0004." + fmt)) != exported);
  }
  const Run bad = run_cli("regen " + q + "/model --frame 20 -o " + q + "/x.obj");
  CHECK(bad.status == 2);
  CHECK(bad.out.find("--frame must be below 20") != std::string::npos);
}
