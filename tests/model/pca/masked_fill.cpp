// The masked texels' renderer data (pca::MaskedFill): prepared at build time,
// stored in the model folder, equal to geom::substitute_masked on synthesised
// faces, and recomputed when absent or stale.
#include "model/pca/masked_fill.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "model/core/atomic_file.h"
#include "model/core/error.h"
#include "model/geom/coarse.h"
#include "model/geom/surface.h"
#include "model/pca/build.h"
#include "model/pca/model_io.h"
#include "model/pca/synthesis.h"
#include "tests/helpers.h"

using namespace hf;
using namespace hf::pca;
namespace fs = std::filesystem;

namespace {

// A 3 x 3 grid of landmarks over [6, R - 6]^2 (8 triangles, 0.5 mm a texel),
// frames = smooth random combinations of 3 patterns, and a mask with an inner
// mouth, two eyes and everything beyond the face's border.
AppearanceModel grid_model(int R = 48) {
  geom::CoarseTopology topo;
  topo.image_size = R;
  const int L = 9;
  topo.mean_img.resize(L, 2);
  topo.mean_px.resize(L, 2);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const float x = 6.f + i * (R - 12) / 2.f, y = 6.f + j * (R - 12) / 2.f;
      topo.mean_img.row(3 * j + i) << x, y;
      topo.mean_px.row(3 * j + i) << x, y;
    }
  std::vector<Eigen::Vector3i> tris;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const int a = 3 * j + i, b = a + 1, c = a + 3, d = a + 4;
      for (Eigen::Vector3i t : {Eigen::Vector3i(a, b, d), Eigen::Vector3i(a, d, c)}) {
        const Eigen::Vector2f p = topo.mean_img.row(t[0]), q = topo.mean_img.row(t[1]),
                              r = topo.mean_img.row(t[2]);
        const Eigen::Vector2f u = q - p, v = r - p;
        if (u.x() * v.y() - u.y() * v.x() > 0) std::swap(t[1], t[2]);  // counter-clockwise, y down
        tris.push_back(t);
      }
    }
  topo.triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t t = 0; t < tris.size(); ++t)
    topo.triangles.row(static_cast<Eigen::Index>(t)) = tris[t].transpose();
  topo.used = geom::ValidMask::Constant(L, true);

  const geom::TexelMap tm = geom::build_texel_map(topo);
  cv::Mat mask = (tm.triangle < 0);  // beyond the face
  cv::ellipse(mask, cv::Point(R / 2, R * 2 / 3), cv::Size(R / 6, R / 14), 0, 0, 360,
              cv::Scalar(255), cv::FILLED);
  cv::circle(mask, cv::Point(R / 3, R / 3), R / 12, cv::Scalar(255), cv::FILLED);
  cv::circle(mask, cv::Point(2 * R / 3, R / 3), R / 12, cv::Scalar(255), cv::FILLED);

  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<geom::EncodedFrame> frames;
  for (int f = 0; f < 8; ++f) {
    const float w[3] = {g(rng), g(rng), g(rng)};
    geom::EncodedFrame e;
    e.frame = f;
    e.shape3d.resize(L, 3);
    for (int i = 0; i < L; ++i)
      e.shape3d.row(i) << 0.5f * topo.mean_img(i, 0), 0.5f * topo.mean_img(i, 1), w[i % 3] * 0.3f;
    e.height.create(R, R, CV_32FC1);
    e.texture.create(R, R, CV_32FC3);
    for (int y = 0; y < R; ++y)
      for (int x = 0; x < R; ++x) {
        const float u = x / float(R), v = y / float(R);
        e.height.at<float>(y, x) =
            3.f * std::sin(3 * u) + w[0] * u * v + w[1] * std::cos(4 * v) + w[2] * u;
        e.texture.at<cv::Vec3f>(y, x) = {0.5f + 0.1f * w[0] * u, 0.4f + 0.1f * w[1] * v,
                                         0.3f + 0.1f * w[2] * u * v};
      }
    e.missing = cv::Mat::zeros(R, R, CV_8UC1);
    frames.push_back(std::move(e));
  }
  return build_model(topo, mask, frames);
}

// The prepared synthesis at the fill's texels: fills of mean + sum b_k mode_k,
// then the affine substitute.
void prepared_synthesis(const MaskedFill& f, const Eigen::VectorXf& b, cv::Mat& height,
                        cv::Mat& texture) {
  const int T = f.num_texels();
  Eigen::VectorXf h = f.height.col(0), t = f.texture.col(0);
  for (Eigen::Index k = 0; k < b.size(); ++k)
    h += b[k] * f.height.col(k + 1), t += b[k] * f.texture.col(k + 1);
  const int R = height.cols;
  for (int i = 0; i < T; ++i) {
    const int y = f.texels[i] / R, x = f.texels[i] % R;
    height.at<float>(y, x) = h[i] + f.substitute(i, 4);
    for (int c = 0; c < 3; ++c)
      texture.at<cv::Vec3f>(y, x)[c] = f.substitute(i, 3) * t[3 * i + c] + f.substitute(i, c);
  }
}

}  // namespace

TEST_CASE("masked fill: equals geom::substitute_masked on synthesised faces, mouth and eyes only",
          "[pca][masked_fill]") {
  const AppearanceModel m = grid_model();
  const int R = m.image_size();
  REQUIRE(m.num_modes() >= 2);
  const MaskedFill f = prepare_masked_fill(m);
  const geom::TexelMap tm = geom::build_texel_map(m.topology);
  const cv::Mat inner = m.mask & (tm.triangle >= 0);
  const auto regions = geom::mask_regions(inner, tm);
  REQUIRE(regions.size() == 3);
  // Exactly the mouth's and eyes' texels; nothing beyond the face.
  CHECK(f.num_texels() == cv::countNonZero(inner));
  for (int t : f.texels) CHECK(tm.triangle.at<int>(t / R, t % R) >= 0);
  CHECK(f.num_texels() < cv::countNonZero(m.mask) / 2);

  const Eigen::Vector2f mmpt = geom::mm_per_texel_xy(m.topology, m.mean_shape);
  for (int fr : {0, 3, 7}) {
    const Eigen::VectorXf b = m.frames[fr].params;
    Synthesis ref = synthesize(m, b);
    geom::substitute_masked(ref.height, ref.texture, regions, mmpt);
    Synthesis mine = synthesize(m, b);
    prepared_synthesis(f, b, mine.height, mine.texture);
    const double eh = cv::norm(mine.height, ref.height, cv::NORM_INF);
    const double et = cv::norm(mine.texture, ref.texture, cv::NORM_INF);
    INFO("frame " << fr << ": height " << eh << " mm, texture " << et);
    CHECK(eh < 1e-3);
    CHECK(et < 1e-3);
    // The substitute changed something: the mouth is set back.
    CHECK(cv::norm(mine.height, synthesize(m, b).height, cv::NORM_INF) > 1.0);
  }
}

TEST_CASE("masked fill: stored in the model folder, read back exactly, and old folders compute it",
          "[pca][masked_fill][model_io]") {
  AppearanceModel m = grid_model();
  m.masked_fill = prepare_masked_fill(m);
  test::TempDir tmp("masked_fill_io");
  save_model(tmp / "model", m);
  REQUIRE(fs::exists(tmp / "model" / "masked_fill.bin"));
  const AppearanceModel l = load_model(tmp / "model");
  REQUIRE_FALSE(l.masked_fill.empty());
  CHECK(l.masked_fill.texels == m.masked_fill.texels);
  CHECK(l.masked_fill.height == m.masked_fill.height);
  CHECK(l.masked_fill.texture == m.masked_fill.texture);
  CHECK(l.masked_fill.substitute == m.masked_fill.substitute);
  CHECK(same_substitute_options(l.masked_fill.options, geom::SubstituteOptions{}));
  CHECK(masked_fill_matches(l.masked_fill, l, {}));

  // A fill made by another version of prepare_masked_fill is not used.
  {
    nlohmann::json j = nlohmann::json::parse(read_file(tmp / "model" / "model.json"));
    j["masked_fill"]["version"] = kMaskedFillVersion + 1;
    write_file_atomic(tmp / "model" / "model.json", j.dump());
    CHECK(load_model(tmp / "model").masked_fill.empty());
  }

  // A folder from before masked_fill.bin: loads, and the renderer's data is
  // computed from its (quantised) images, close to the stored one.
  fs::remove(tmp / "model" / "masked_fill.bin");
  nlohmann::json j = nlohmann::json::parse(read_file(tmp / "model" / "model.json"));
  j.erase("masked_fill");
  write_file_atomic(tmp / "model" / "model.json", j.dump());
  const AppearanceModel old = load_model(tmp / "model");
  CHECK(old.masked_fill.empty());
  const MaskedFill c = masked_fill_for(old);
  REQUIRE(c.texels == m.masked_fill.texels);
  CHECK((c.height - m.masked_fill.height).cwiseAbs().maxCoeff() < 1e-3);
  CHECK((c.texture - m.masked_fill.texture).cwiseAbs().maxCoeff() < 1e-3);
  CHECK((c.substitute - m.masked_fill.substitute).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("masked fill: a stale fill (edited mask, other options) is not used",
          "[pca][masked_fill]") {
  AppearanceModel m = grid_model();
  m.masked_fill = prepare_masked_fill(m);
  CHECK(masked_fill_matches(m.masked_fill, m, {}));
  geom::SubstituteOptions deeper;
  deeper.mouth_depth_mm = 9.f;
  deeper.max_slope = 10.f;  // (the default bound keeps this small mouth shallow)
  CHECK_FALSE(masked_fill_matches(m.masked_fill, m, deeper));
  const MaskedFill d = masked_fill_for(m, deeper);
  CHECK(d.substitute.col(4).minCoeff() < m.masked_fill.substitute.col(4).minCoeff() - 2.f);

  AppearanceModel edited = m;  // the GUI's mask preview: same modes, new mask
  cv::circle(edited.mask, cv::Point(24, 16), 3, cv::Scalar(255), cv::FILLED);
  CHECK_FALSE(masked_fill_matches(edited.masked_fill, edited, {}));
  const MaskedFill e = masked_fill_for(edited);
  CHECK(e.num_texels() > m.masked_fill.num_texels());
}

TEST_CASE("masked fill: a damaged masked_fill.bin is refused with its name",
          "[pca][masked_fill][model_io]") {
  AppearanceModel m = grid_model();
  m.masked_fill = prepare_masked_fill(m);
  test::TempDir tmp("masked_fill_bad");
  const fs::path dir = tmp / "model";
  save_model(dir, m);
  const std::string good = read_file(dir / "masked_fill.bin");
  write_file_atomic(dir / "masked_fill.bin", good.substr(0, good.size() - 4));
  CHECK_THROWS_WITH(load_model(dir),
                    Catch::Contains("masked_fill.bin") && Catch::Contains("bytes"));
  std::string bad = good;
  bad[0] = 'X';
  write_file_atomic(dir / "masked_fill.bin", bad);
  CHECK_THROWS_WITH(load_model(dir),
                    Catch::Contains("masked_fill.bin") && Catch::Contains("bad header"));
  // A texel the mask models (0 in mask.png) cannot be a masked one.
  bad = good;
  const int32_t unmasked = m.texels[m.texels.size() / 2];
  std::memcpy(bad.data() + 20, &unmasked, 4);
  write_file_atomic(dir / "masked_fill.bin", bad);
  CHECK_THROWS_WITH(load_model(dir), Catch::Contains("masked_fill.bin"));
  fs::remove(dir / "masked_fill.bin");
  CHECK_THROWS_WITH(load_model(dir),
                    Catch::Contains("masked_fill.bin") && Catch::Contains("missing"));
}
