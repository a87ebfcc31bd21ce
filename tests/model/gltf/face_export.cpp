// The exporter's adapter: AppearanceModel + LodGrid -> morph targets, on a
// small model built by hand whose shape and heights the test knows.
#include "model/gltf/face_export.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <nlohmann/json.hpp>

#include "model/core/error.h"
#include "model/geom/lod.h"
#include "model/gltf/gltf_io.h"
#include "model/pca/masked_fill.h"
#include "tests/helpers.h"
#include "tests/model/gltf/node_tools.h"
#include "tests/model/gltf/test_model.h"

using namespace hf;

using test::kR;
using test::make_model;

TEST_CASE("face export: regeneration without heights is linear, so the targets are exact",
          "[gltf][face]") {
  pca::AppearanceModel m = make_model(true);
  m.mask = cv::Mat();  // no substituted eye either (its bulge is a height)
  const gltf::FilledImages img = gltf::fill_model_images(m, -1, false);
  const geom::LodGrid grid = geom::build_lod_grid(m.topology, 4);
  gltf::FaceExportOptions o;
  const gltf::LinearFace f = gltf::linearise(m, grid, img, o);
  REQUIRE(f.num_modes() == 3);
  CHECK(f.mean.rows() == grid.num_points());
  Eigen::MatrixXf params(3, 3);
  params << 12, 0, 0, -5, 6, 3, 1, -2, -3;
  const gltf::LinearityReport r = gltf::linearisation_error(m, grid, img, f, params);
  CHECK(r.samples == 3);
  CHECK(r.max_mm < 1e-4);
  CHECK(r.max_params_sd == Approx(3.0));
  CHECK(f.lower[0] == Approx(-12.0f));
  CHECK(f.upper[2] == Approx(3.0f));
}

TEST_CASE("face export: the linear form stays close to the exact regeneration with heights",
          "[gltf][face]") {
  const pca::AppearanceModel m = make_model();
  const gltf::FilledImages img = gltf::fill_model_images(m, -1, false);
  const geom::LodGrid grid = geom::build_lod_grid(m.topology, 6);
  const gltf::LinearFace f = gltf::linearise(m, grid, img, gltf::FaceExportOptions{});
  // The mean is exact.
  CHECK((f.mean - gltf::regenerate_positions(m, grid, img, Eigen::VectorXf::Zero(3)))
            .cwiseAbs()
            .maxCoeff() == 0.0f);
  // A height-only mode moves vertices along the (fixed) normals: linear.
  Eigen::MatrixXf p(1, 3);
  p << 0, 2, 0;
  CHECK(gltf::linearisation_error(m, grid, img, f, p).max_mm < 1e-4);
  // Shape and heights together bend the normals: not linear, but close.
  p << 8, -4, 2;
  const gltf::LinearityReport r = gltf::linearisation_error(m, grid, img, f, p);
  WARN("linear vs exact at (2, -2, 2) sd: max " << r.max_mm << " mm, rms " << r.rms_mm << " mm");
  CHECK(r.max_mm > 1e-4);
  CHECK(r.max_mm < 0.5);
}

TEST_CASE(
    "face export: the eyes and the inner mouth as the app draws them, outside texels filled "
    "smoothly",
    "[gltf][face]") {
  const pca::AppearanceModel m = make_model();
  const gltf::FilledImages img = gltf::fill_model_images(m, -1, true);
  // Inside the eye mask: the renderer's substitute (engine::face_data_from_model),
  // texture' = a fill + c and height' = fill + offset, for the mean; a fill
  // for the modes.
  const pca::MaskedFill fill = pca::masked_fill_for(m);
  REQUIRE(fill.num_texels() > 0);
  cv::Mat colour, offset;
  pca::substitute_maps(fill, kR, colour, offset);
  cv::Mat h = pca::mean_height_image(m), t = pca::mean_texture_image(m);
  pca::apply_masked_fill(fill, 0, h, t);
  cv::Mat h2 = pca::mode_height_image(m, 2), t2 = pca::mode_texture_image(m, 2);
  pca::apply_masked_fill(fill, 3, h2, t2);
  int eye = 0;
  for (int i = 0; i < fill.num_texels(); ++i) {
    const int y = fill.texels[i] / kR, x = fill.texels[i] % kR;
    const cv::Vec4f s = colour.at<cv::Vec4f>(y, x);
    for (int c = 0; c < 3; ++c) {
      CHECK(img.mean_texture.at<cv::Vec3f>(y, x)[c] ==
            Approx(s[3] * t.at<cv::Vec3f>(y, x)[c] + s[c]).margin(1e-5));
      CHECK(img.texture_modes[2].at<cv::Vec3f>(y, x)[c] ==
            Approx(s[3] * t2.at<cv::Vec3f>(y, x)[c]).margin(1e-5));
    }
    CHECK(img.mean_height.at<float>(y, x) ==
          Approx(h.at<float>(y, x) + offset.at<float>(y, x)).margin(1e-5));
    CHECK(img.height_modes[2].at<float>(y, x) == Approx(h2.at<float>(y, x)).margin(1e-5));
    eye += std::abs(s[3] - 1) > 1e-3 || std::abs(offset.at<float>(y, x)) > 1e-3;
  }
  CHECK(eye > fill.num_texels() / 2);  // the substitute is not the plain fill
  // Outside the coarse mesh (the 4-texel border): the pull-push fill continues the face.
  CHECK(img.mean_texture.at<cv::Vec3f>(1, 1)[1] == Approx(0.5f).margin(0.01));
  CHECK(img.texture_modes.size() == 3);
}

TEST_CASE(
    "face export: targets fitted to the training frames follow them closer than central "
    "differences",
    "[gltf][face]") {
  const geom::LodGrid grid = geom::build_lod_grid(make_model().topology, 6);
  Eigen::MatrixXf train(20, 3);
  {
    const pca::AppearanceModel m = make_model();
    for (int f = 0; f < 20; ++f) train.row(f) = m.frames[f].params.transpose();
  }
  // A linear model (no heights): the fit is exact, like the central differences.
  {
    pca::AppearanceModel m = make_model(true);
    m.mask = cv::Mat();  // no substituted eye either (its bulge is a height)
    const gltf::FilledImages img = gltf::fill_model_images(m, -1, false);
    const gltf::LinearFace f =
        gltf::linearise(m, grid, img, gltf::FaceExportOptions{}, nullptr, &train);
    CHECK(gltf::linearisation_error(m, grid, img, f, train).max_mm < 1e-3);
  }
  // With heights, regeneration bends: the fit cuts the error over the frames
  // (measured: max 0.0141 -> 0.00495 mm, rms 0.00183 -> 0.00110 mm; least
  // squares alone, without the worst vertices refitted for their maximum:
  // max 0.0055, rms 0.00106 mm).
  const pca::AppearanceModel m = make_model();
  const gltf::FilledImages img = gltf::fill_model_images(m, -1, false);
  const gltf::LinearFace cd = gltf::linearise(m, grid, img, gltf::FaceExportOptions{});
  const gltf::LinearFace fit =
      gltf::linearise(m, grid, img, gltf::FaceExportOptions{}, nullptr, &train);
  const gltf::LinearityReport a = gltf::linearisation_error(m, grid, img, cd, train);
  const gltf::LinearityReport b = gltf::linearisation_error(m, grid, img, fit, train);
  WARN("over the 20 training frames: central differences max "
       << a.max_mm << " rms " << a.rms_mm << " mm; fitted max " << b.max_mm << " rms " << b.rms_mm
       << " mm");
  CHECK(a.rms_mm > 1e-3);
  CHECK(b.rms_mm < 0.7 * a.rms_mm);
  CHECK(b.max_mm < 0.37 * a.max_mm);  // least squares alone: 0.39
  // The export fits by default and reports over every training frame.
  gltf::FaceExportOptions o;
  o.lod = 6;
  const gltf::FaceExport e = gltf::build_face_export(m, o);
  CHECK(e.linearity.samples == 20);
  CHECK(e.linearity.rms_mm == Approx(b.rms_mm).epsilon(1e-3));
  o.fit_training = false;
  CHECK(gltf::build_face_export(m, o).linearity.rms_mm == Approx(a.rms_mm).epsilon(1e-3));
}

TEST_CASE("face export: the training performance becomes the animation, with the pose",
          "[gltf][face]") {
  const pca::AppearanceModel m = make_model();
  gltf::FaceExportOptions o;
  o.lod = 4;
  const gltf::FaceExport e = gltf::build_face_export(m, o);
  REQUIRE(e.asset.animations.size() == 1);
  const gltf::Animation& a = e.asset.animations[0];
  CHECK(a.num_frames() == 20);
  CHECK(a.duration() == Approx(19 / 25.0f));
  CHECK(a.translation(4, 0) == Approx(2.0f));
  CHECK(a.scale.empty());
  CHECK(a.weights.minCoeff() >= 0.0f);
  CHECK(a.weights.maxCoeff() <= 1.0f);
  CHECK(e.modes == 3);
  CHECK(e.vertices == e.asset.mesh.num_vertices());
  CHECK(e.linearity.samples == 20);
  // Training parameters reach 1 sd at most: the targets span +-3 sd.
  CHECK(e.face.upper[0] == Approx(12.0f));
}

TEST_CASE("face export: a .glb of the model round-trips the linear synthesis within 1e-3 mm",
          "[gltf][face]") {
  const pca::AppearanceModel m = make_model();
  test::TempDir dir("face_export");
  for (const auto mapping : {gltf::WeightMapping::ShiftToLower, gltf::WeightMapping::SplitSigned}) {
    gltf::FaceExportOptions o;
    o.lod = 8;
    o.mapping = mapping;
    const gltf::FaceExport e = gltf::build_face_export(m, o);
    gltf::write_gltf(dir / "face.glb", e.asset);
    const gltf::Asset back = gltf::read_gltf(dir / "face.glb");
    const gltf::ParamSequence seq = gltf::training_sequence(m, -1);
    double worst = 0;
    for (int i = 0; i < seq.params.rows(); ++i) {
      const Eigen::VectorXf w = back.animations[0].weights.row(i).transpose();
      const MatX3f x = gltf::morphed_positions(back.mesh, w);
      const MatX3f want = gltf::linear_positions(e.face, seq.params.row(i).transpose());
      worst = std::max(worst, static_cast<double>((x - want).cwiseAbs().maxCoeff()));
    }
    CHECK(worst < 1e-3);
    WARN("LOD 8 (" << e.vertices << " vertices), " << e.asset.mesh.num_targets()
                   << " targets: tinygltf round trip " << worst
                   << " mm from the linear synthesis; linear vs exact regeneration over the "
                   << e.linearity.samples << " training frames: max " << e.linearity.max_mm
                   << " mm, rms " << e.linearity.rms_mm << " mm");
  }
}

TEST_CASE("face export: a parameter track in sd units drives the animation", "[gltf][face]") {
  const pca::AppearanceModel m = make_model();
  gltf::ParamTrack t;
  t.times = {0.0f, 1.0f};
  t.params = Eigen::MatrixXf(2, 4);
  t.params << 1, 0, 0, 9, -2, 1, 0, 9;  // a fourth mode the model lacks
  std::vector<std::string> warnings;
  const gltf::ParamSequence s = gltf::track_sequence(m, t, -1, &warnings);
  CHECK(s.params(0, 0) == Approx(4.0f));
  CHECK(s.params(1, 0) == Approx(-8.0f));
  CHECK(s.params(1, 1) == Approx(2.0f));
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::Matchers::Contains("dropped"));
  gltf::FaceExportOptions o;
  o.lod = 3;
  o.animation = gltf::AnimationSource::Track;
  t.params << 5, 0, 0, 0, -2, 1, 0, 0;  // beyond the +-3 sd range: the range widens
  const gltf::FaceExport e = gltf::build_face_export(m, o, &t);
  CHECK(e.face.upper[0] == Approx(20.0f));
  CHECK(e.asset.animations[0].rotation.empty());
}

TEST_CASE("face export: the model's .glb passes the validator and loads in three.js",
          "[gltf][face][node]") {
  test::TempDir dir("face_export_node");
  if (!test::node_tools_ready(dir.path())) return;
  const pca::AppearanceModel m = make_model();
  gltf::FaceExportOptions o;
  o.lod = 6;
  o.color_morphs = true;
  const gltf::FaceExport e = gltf::build_face_export(m, o);
  gltf::WriteOptions w;
  w.encoding = gltf::Encoding::Quantized;
  gltf::write_gltf(dir / "face.glb", e.asset, w);
  const test::CommandResult v = test::run_node("validate.mjs", dir / "face.glb", dir / "v.log");
  INFO(v.output);
  CHECK(v.status == 0);
  const test::CommandResult r = test::run_node("load_three.mjs", dir / "face.glb", dir / "t.log");
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  CHECK(j["meshes"][0]["morphTargets"] == 3);
  CHECK(j["meshes"][0]["targetNames"] == nlohmann::json({"mode_1", "mode_2", "mode_3"}));
  CHECK(j["animations"][0]["duration"].get<double>() == Approx(19 / 25.0));
}
