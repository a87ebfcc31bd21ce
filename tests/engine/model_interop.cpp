// The GPU synthesis and LOD displacement against the model's CPU code:
// pca::synthesize + geom::substitute_masked, geom::regenerate_mesh.
#include "engine/render/model_interop.h"

#include <catch2/catch.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "engine/render/face_renderer.h"
#include "gl_fixture.h"
#include "model/geom/coarse.h"
#include "model/geom/lod.h"
#include "model/geom/mask.h"
#include "model/geom/surface.h"
#include "model/pca/build.h"
#include "model/pca/masked_fill.h"
#include "model/pca/synthesis.h"
#include "test_face.h"

using namespace hf;

namespace {

// A small model trained on frames the test generates: the test face's mean
// plus random combinations of its modes, with a mouth-like mask.
pca::AppearanceModel make_model(int R) {
  const engine::FaceData d = test::make_test_face(R, 5, 3, 11);
  geom::CoarseTopology topo = test::topology_of(d);
  topo.used = geom::ValidMask::Constant(d.num_landmarks(), true);
  cv::Mat mask = cv::Mat::zeros(R, R, CV_8UC1);
  cv::ellipse(mask, cv::Point(R / 2, R * 2 / 3), cv::Size(R / 6, R / 14), 0, 0, 360,
              cv::Scalar(255), cv::FILLED);
  std::mt19937 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<geom::EncodedFrame> frames;
  for (int f = 0; f < 8; ++f) {
    geom::EncodedFrame e;
    e.frame = f;
    e.shape3d.resize(d.num_landmarks(), 3);
    e.height = d.mean_height.clone();
    e.texture = d.mean_texture.clone();
    std::vector<float> w{g(rng), g(rng), g(rng)};
    for (int i = 0; i < d.num_landmarks(); ++i) {
      glm::vec3 p = d.mean_shape[i];
      for (int k = 0; k < 3; ++k) p += w[k] * d.shape_modes[k][i];
      e.shape3d.row(i) << p.x, p.y, p.z;
    }
    for (int k = 0; k < 3; ++k) {
      e.height += w[k] * d.height_modes[k];
      e.texture += w[k] * d.texture_modes[k];
    }
    e.missing = cv::Mat::zeros(R, R, CV_8UC1);
    frames.push_back(e);
  }
  return pca::build_model(topo, mask, frames);
}

}  // namespace

TEST_CASE("model interop: GPU synthesis equals pca::synthesize with geom's substitutes",
          "[render][model]") {
  test::gl();
  const int R = 48;
  const pca::AppearanceModel model = make_model(R);
  REQUIRE(model.num_modes() >= 2);
  const engine::FaceData d = engine::face_data_from_model(model);
  REQUIRE_FALSE(d.substitute.empty());
  engine::FaceRenderer r(d);
  const geom::TexelMap tm = geom::build_texel_map(model.topology);
  const auto regions = geom::mask_regions(model.mask, tm);
  const Eigen::Vector2f mmpt = geom::mm_per_texel_xy(model.topology, model.mean_shape);
  for (int f : {0, 3, 7}) {
    const Eigen::VectorXf b = model.frames[f].params;
    r.set_params(std::vector<float>(b.data(), b.data() + b.size()));
    pca::Synthesis cpu = pca::synthesize(model, b);
    geom::substitute_masked(cpu.height, cpu.texture, regions, mmpt);
    const cv::Mat gh = r.read_height(), gt = r.read_texture();
    const double eh = cv::norm(gh, cpu.height, cv::NORM_INF),
                 et = cv::norm(gt, cpu.texture, cv::NORM_INF);
    INFO("frame " << f << ": height max error " << eh << " mm, texture " << et);
    CHECK(eh < 1e-3);
    CHECK(et < 1e-3);
    const auto shape = r.read_coarse_shape();
    float es = 0;
    for (int i = 0; i < model.num_landmarks(); ++i)
      es = std::max(es, glm::length(shape[i] - glm::vec3(cpu.shape3d(i, 0), cpu.shape3d(i, 1),
                                                         cpu.shape3d(i, 2))));
    CHECK(es < 1e-3f);
  }
}

TEST_CASE("model interop: the mean-first face data and mode layers equal face_data_from_model's",
          "[render][model]") {
  const int R = 48;
  pca::AppearanceModel model = make_model(R);
  model.masked_fill = pca::prepare_masked_fill(model);
  const engine::FaceData d = engine::face_data_from_model(model);
  const engine::FaceData m = engine::face_data_without_modes(model, model.masked_fill);
  CHECK(m.num_modes() == d.num_modes());
  CHECK(m.height_modes.empty());
  CHECK(m.texture_modes.empty());
  CHECK(m.sd == d.sd);
  CHECK(cv::norm(m.mean_height, d.mean_height, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(m.mean_texture, d.mean_texture, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(m.substitute, d.substitute, cv::NORM_INF) == 0.0);
  CHECK(cv::norm(m.substitute_height, d.substitute_height, cv::NORM_INF) == 0.0);
  REQUIRE(cv::countNonZero(model.mask) > 0);
  for (int k = 0; k < model.num_modes(); ++k) {
    const cv::Mat layer =
        engine::face_mode_layer(model, model.masked_fill, k, model.texture_modes.col(k).data(),
                                model.height_modes.col(k).data());
    REQUIRE(layer.type() == CV_32FC4);
    cv::Mat t, h;
    cv::cvtColor(layer, t, cv::COLOR_BGRA2BGR);
    cv::extractChannel(layer, h, 3);
    CHECK(cv::norm(t, d.texture_modes[k], cv::NORM_INF) == 0.0);
    CHECK(cv::norm(h, d.height_modes[k], cv::NORM_INF) == 0.0);
  }
}

TEST_CASE("model interop: GPU LOD displacement equals geom::regenerate_mesh", "[render][model]") {
  test::gl();
  const int R = 48;
  const pca::AppearanceModel model = make_model(R);
  const engine::FaceData d = engine::face_data_from_model(model);
  engine::FaceRenderer r(d);
  for (int level : {1, 3, 8}) {
    const geom::LodGrid grid = geom::build_lod_grid(model.topology, level);
    r.set_grid(engine::grid_from_lod(grid));
    CHECK(r.num_grid_triangles() == grid.num_faces());
    const Eigen::VectorXf b = model.frames[2].params;
    r.set_params(std::vector<float>(b.data(), b.data() + b.size()));
    pca::Synthesis cpu = pca::synthesize(model, b);
    geom::substitute_masked(cpu.height, cpu.texture,
                            geom::mask_regions(model.mask, geom::build_texel_map(model.topology)),
                            geom::mm_per_texel_xy(model.topology, model.mean_shape));
    const Mesh mesh = geom::regenerate_mesh(grid, model.topology, cpu.shape3d, cpu.height);
    const auto v = r.capture_vertices();
    REQUIRE(static_cast<int>(v.size()) == mesh.num_vertices());
    float worst = 0;
    for (int i = 0; i < mesh.num_vertices(); ++i)
      worst =
          std::max(worst, glm::length(v[i] - glm::vec3(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2))));
    INFO("level " << level << ": worst vertex distance " << worst << " mm");
    CHECK(worst < 2e-3f);
  }
}
