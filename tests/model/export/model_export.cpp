// The one export path of the CLI and the app (model/export/model_export.h):
// its options text, its checks, and what it writes, on the small hand-built
// model whose frames the test knows.
#include "model/export/model_export.h"

#include <catch2/catch.hpp>
#include <filesystem>

#include "model/anim/keys.h"
#include "model/core/error.h"
#include "model/gltf/gltf_io.h"
#include "model/pca/local_controls.h"
#include "tests/helpers.h"
#include "tests/model/gltf/test_model.h"

using namespace hf;
using Catch::Contains;

TEST_CASE("model export: the options text sets every option and names a bad item", "[export]") {
  const exports::ModelExportOptions o = exports::parse_export_options(
      " lod=4, modes=2,range=2.5,animation=keys.json,split-signed,color-morphs,quantize,compress,"
      "central-differences");
  CHECK(o.face.lod == 4);
  CHECK(o.face.modes == 2);
  CHECK(o.face.range_sd == 2.5f);
  CHECK(o.animation == exports::AnimationChoice::File);
  CHECK(o.animation_file == "keys.json");
  CHECK(o.face.mapping == gltf::WeightMapping::SplitSigned);
  CHECK(o.face.color_morphs);
  CHECK(!o.face.fit_training);
  CHECK(o.encoding == gltf::Encoding::Quantized);
  CHECK(o.compression == gltf::Compression::Meshopt);
  CHECK(o.kind == exports::ExportKind::Gltf);

  const auto m = exports::parse_export_options("meshes=ply,model-space,modes=0,animation=authored");
  CHECK(m.kind == exports::ExportKind::Meshes);
  CHECK(m.mesh_format == exports::MeshFormat::Ply);
  CHECK(!m.posed);
  CHECK(m.face.modes == -1);  // all
  CHECK(m.animation == exports::AnimationChoice::Authored);
  // Options apply on top of a base.
  exports::ModelExportOptions base;
  base.face.lod = 12;
  CHECK(exports::parse_export_options("quantize", base).face.lod == 12);

  CHECK_THROWS_WITH(exports::parse_export_options("lod=0"), Contains("between 1 and 64"));
  CHECK_THROWS_WITH(exports::parse_export_options("lod=x"), Contains("lod=x"));
  CHECK_THROWS_WITH(exports::parse_export_options("range=-1"), Contains("positive"));
  CHECK_THROWS_WITH(exports::parse_export_options("meshes=fbx"), Contains("'meshes=fbx'"));
  CHECK_THROWS_WITH(exports::parse_export_options("quantize=1"), Contains("'quantize=1'"));
  CHECK_THROWS_WITH(exports::parse_export_options("lod=4,wobble"), Contains("'wobble'"));
}

TEST_CASE("model export: options that cannot be exported are refused before any work", "[export]") {
  exports::ModelExportOptions o;
  o.out = "face.obj";
  CHECK_THROWS_WITH(exports::check_export_options(o), Contains("must end in .glb or .gltf"));
  o.out = "dir";
  o.kind = exports::ExportKind::Meshes;
  o.animation = exports::AnimationChoice::None;
  CHECK_THROWS_WITH(exports::check_export_options(o), Contains("meshes need an animation"));
  o.animation = exports::AnimationChoice::Authored;
  CHECK_THROWS_WITH(exports::check_export_options(o), Contains("no keys"));
  o.animation = exports::AnimationChoice::File;
  CHECK_THROWS_WITH(exports::check_export_options(o), Contains("animation file"));
  o.animation = exports::AnimationChoice::Training;
  CHECK_NOTHROW(exports::check_export_options(o));
  o.face.lod = 65;
  CHECK_THROWS_WITH(exports::check_export_options(o), Contains("between 1 and 64"));
}

TEST_CASE("model export: glTF and per-frame meshes of the training performance", "[export]") {
  const pca::AppearanceModel model = test::make_model();
  REQUIRE(model.num_frames() >= 2);
  test::TempDir dir("model_export");

  exports::ModelExportOptions o;
  o.out = dir / "face.glb";
  o.face.lod = 3;
  o.face.modes = 2;
  o.face.mapping = gltf::WeightMapping::SplitSigned;
  const exports::ModelExportReport r = exports::export_model(model, o);
  const gltf::Asset a = gltf::read_gltf(o.out);
  CHECK(a.mesh.num_targets() == 4);
  CHECK(r.json["targets"] == 4);
  CHECK(r.json["modes"] == 2);
  CHECK(r.json["lod"] == 3);
  CHECK(r.json["bytes"].get<std::uintmax_t>() == std::filesystem::file_size(o.out));
  REQUIRE(a.animations.size() == 1);
  CHECK(r.json["animation_frames"] == model.num_frames());
  CHECK(a.animations[0].duration() == Approx((model.num_frames() - 1) / model.fps));
  CHECK_THAT(r.summary, Contains("face.glb") && Contains("4 morph targets"));
  CHECK(r.warnings.empty());  // 4 targets x 2 attributes: what glTF guarantees
  // More morphed attributes than glTF guarantees: warned, once.
  {
    REQUIRE(model.num_modes() >= 3);
    exports::ModelExportOptions many = o;
    many.out = dir / "many.glb";
    many.face.modes = 3;
    const exports::ModelExportReport w = exports::export_model(model, many);
    REQUIRE(w.warnings.size() == 1);
    CHECK_THAT(w.warnings[0], Contains("12 morphed attributes"));
  }

  exports::ModelExportOptions mo = o;
  mo.kind = exports::ExportKind::Meshes;
  mo.out = dir / "meshes";
  const exports::ModelExportReport mr = exports::export_model(model, mo);
  CHECK(mr.json["frames"] == model.num_frames());
  CHECK(std::filesystem::exists(dir / "meshes" / "frame_0000.obj"));
  CHECK(mr.json["vertices"].get<int>() > 0);
  CHECK_THAT(mr.summary, Contains("meshes"));

  // An animation file that is not there: an error naming it.
  exports::ModelExportOptions f = o;
  f.animation = exports::AnimationChoice::File;
  f.animation_file = dir / "missing.json";
  CHECK_THROWS_WITH(exports::export_model(model, f), Contains("missing.json"));
}

TEST_CASE("model export: a keys file with control curves is exported through the model's controls",
          "[export][anim]") {
  const pca::AppearanceModel model = test::make_model();
  const pca::LocalControls lc = pca::compute_local_controls(model);
  test::TempDir dir("model_export_controls");
  anim::Animation a;
  a.fps = 10;
  a.curves.push_back({{anim::Target::Kind::Control, 1},
                      anim::Interpolation::Linear,
                      {{0.0, 0.0}, {0.5, 2.0}},
                      lc.controls[1].name});
  anim::write_keys(dir / "keys.json", a);
  exports::ModelExportOptions o;
  o.out = dir / "meshes";
  o.kind = exports::ExportKind::Meshes;
  o.face.lod = 2;
  o.animation = exports::AnimationChoice::File;
  o.animation_file = dir / "keys.json";
  const exports::ModelExportReport r = exports::export_model(model, o);
  CHECK(r.json["frames"] == 6);
  // The caller's controls are taken as they are: a renamed control refuses the curve.
  pca::LocalControls renamed = lc;
  renamed.controls[1].name = "not " + lc.controls[1].name;
  o.controls = std::make_shared<const pca::LocalControls>(renamed);
  CHECK_THROWS_WITH(exports::export_model(model, o),
                    Contains("keys.json: the curve on \"control\": 1 is named"));
}
