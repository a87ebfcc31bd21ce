// The GPU path of atlas reprojection agrees with the CPU reference.
#include <catch2/catch.hpp>
#include <numbers>

#include "engine/ingest/atlas_gl.h"
#include "gl_fixture.h"
#include "model/ingest/atlas.h"
#include "model/ingest/image_ops.h"
#include "model/ingest/rig_sim.h"
#include "tests/model/ingest/fixture.h"

using namespace hf;
using namespace hf::ingest;

namespace {

void compare(const test_ingest::TestHead& head, int atlas_size) {
  hf::test::gl();
  AtlasLayoutOptions lo;
  lo.size = atlas_size;
  const AtlasFrame atlas = make_atlas(head.mesh, head.texture, head.cylinder, lo);
  const cv::Size size(256, 256);
  const CylindricalFrame cpu =
      reproject_atlas(atlas.mesh, atlas.texture, head.cylinder, size, {HoleFill::None});
  const CylindricalFrame gpu =
      engine::reproject_atlas_gpu(atlas.mesh, atlas.texture, head.cylinder, size, {HoleFill::None});
  // Coverage agrees but for texel centres exactly on edges (tie rules differ).
  const int both = cv::countNonZero(cpu.covered & gpu.covered);
  const int either = cv::countNonZero(cpu.covered | gpu.covered);
  INFO("covered by both " << both << ", by either " << either);
  CHECK(either - both <= either / 200);
  const double db = psnr(gpu.texture, cpu.texture, cpu.covered & gpu.covered);
  const double truth = psnr(gpu.texture, head.texture, gpu.covered);
  INFO("GPU vs CPU " << db << " dB; GPU vs truth " << truth << " dB");
  CHECK(db >= 40.0);
  CHECK(truth >= 35.0);
  CHECK((gpu.mesh.UV - cpu.mesh.UV).cwiseAbs().maxCoeff() == 0.f);
}

}  // namespace

TEST_CASE("atlas gpu: agrees with the CPU reference", "[gl][ingest]") {
  compare(test_ingest::make_test_head(256, 60, 90, 2.6f, true), 512);
}

TEST_CASE("atlas gpu: agrees with the CPU reference across the u seam", "[gl][ingest]") {
  compare(test_ingest::make_test_head(256, 40, 120, 2 * std::numbers::pi_v<float>, false), 768);
}
