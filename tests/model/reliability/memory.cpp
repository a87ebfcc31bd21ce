// Scale (issue 9 item 5): the build's memory is estimated from the folder's
// listing and refused up front, with the numbers, when the machine cannot hold it.
#include "model/pipeline/memory.h"

#include <catch2/catch.hpp>

#include "model/core/error.h"
#include "model/pipeline/build.h"
#include "tests/helpers.h"
#include "tests/model/reliability/fixtures.h"

using namespace hf;
namespace fs = std::filesystem;

TEST_CASE("memory estimate: terms follow frames, texture size and resolution",
          "[reliability][memory]") {
  pca::BuildOptions p;
  p.memory_limit_bytes = std::size_t{64} << 30;  // the training data stay in memory
  p.modes = 10;
  pipeline::MemoryEstimate e =
      pipeline::estimate_build_memory(100, 1024, 1024, 10 << 20, 512, true, p);
  // Tracking: a uint8 pyramid (4/3 of the texture) per frame.
  CHECK(e.tracking == 100u * 1024 * 1024 * 4 / 3);
  // Training data: 100 frames x 4 floats x 512^2 texels.
  CHECK(e.store == 100u * 4 * 512 * 512 * 4);
  CHECK_FALSE(e.store_on_disk);
  CHECK(e.modes == 10u * 4 * 512 * 512 * 4);
  // One frame is independent of the number of frames: streamed.
  pipeline::MemoryEstimate e2 =
      pipeline::estimate_build_memory(1000, 1024, 1024, 10 << 20, 512, true, p);
  CHECK(e2.frame == e.frame);
  CHECK(e2.store == 10 * e.store);
  // With a tracks file nothing is tracked; over the limit the training data go to disk.
  p.memory_limit_bytes = std::size_t{1} << 30;
  pipeline::MemoryEstimate e3 =
      pipeline::estimate_build_memory(1000, 1024, 1024, 10 << 20, 1024, false, p);
  CHECK(e3.tracking == 0);
  CHECK(e3.store_on_disk);
  CHECK(e3.store == 0);
  CHECK(e3.total() < e2.total());
}

TEST_CASE(
    "memory estimate: a build the machine cannot hold is refused before work, naming the numbers",
    "[reliability][memory]") {
  hf::test::TempDir tmp("memcheck");
  hf::test::Dome d = hf::test::write_dome(tmp.path(), hf::test::varied(4));
  pipeline::BuildOptions o;
  o.tracks_file = d.tracks;
  o.topology.image_size = 48;
  o.available_memory_bytes = 1 << 20;  // 1 MiB "free"
  bool worked = false;
  Progress progress([&](std::string_view, double) { worked = true; });
  std::string msg;
  try {
    pipeline::build_model(d.scan, tmp / "model", o, progress);
  } catch (const Error& e) {
    msg = e.what();
  }
  CHECK_FALSE(worked);  // refused before the first stage
  CHECK_THAT(msg, Catch::Contains(d.scan.string()) && Catch::Contains("4 frames at 48^2") &&
                      Catch::Contains("0.00 GiB are available") &&
                      Catch::Contains("lower --resolution"));
  CHECK_FALSE(fs::exists(tmp / "model"));
  // The same build with the machine's real free memory goes through and reports its estimate.
  o.available_memory_bytes = 0;
  pipeline::BuildSummary s = pipeline::build_model(d.scan, tmp / "model", o);
  CHECK(s.estimated_mib > 0);
  CHECK(fs::exists(tmp / "model" / "model.json"));
}

TEST_CASE("memory estimate: 1000 frames at 1024^2 fit in a few GiB with the training data on disk",
          "[reliability][memory]") {
  pca::BuildOptions p;                          // the defaults: Auto storage, limit = half the RAM
  p.memory_limit_bytes = std::size_t{8} << 30;  // a 16 GiB machine
  const pipeline::MemoryEstimate e =
      pipeline::estimate_build_memory(1000, 1024, 1024, 8 << 20, 1024, true, p);
  // 1000 x 16 x 1024^2 bytes of training data exceed the limit: a scratch file.
  CHECK(e.store_on_disk);
  CHECK(e.store == 0);
  // What stays resident: the tracking pyramids (1.24 GiB), one frame, 50 modes
  // (0.78 GiB) and the PCA's work: under 2.5 GiB.
  CHECK(e.tracking == std::size_t{1000} * 1024 * 1024 * 4 / 3);
  CHECK(e.modes == std::size_t{50} * 16 * 1024 * 1024);
  CHECK(e.total() < (std::size_t{5} << 29));
  // Checked before work: 2 GiB free is refused with the terms and what to do,
  // 4 GiB goes through.
  std::string msg;
  try {
    pipeline::check_build_memory(e, std::size_t{2} << 30, "SCAN", 1000, 1024);
  } catch (const Error& err) {
    msg = err.what();
  }
  CHECK_THAT(msg, Catch::Contains("1000 frames at 1024^2") &&
                      Catch::Contains("training data on disk") &&
                      Catch::Contains("2.00 GiB are available") && Catch::Contains("--tracks"));
  CHECK_NOTHROW(pipeline::check_build_memory(e, std::size_t{4} << 30, "SCAN", 1000, 1024));
  // With room for it in memory (a 64 GiB limit) the same build needs 16 GiB more.
  p.memory_limit_bytes = std::size_t{64} << 30;
  const pipeline::MemoryEstimate m =
      pipeline::estimate_build_memory(1000, 1024, 1024, 8 << 20, 1024, true, p);
  CHECK_FALSE(m.store_on_disk);
  CHECK(m.total() - e.total() == std::size_t{1000} * 16 * 1024 * 1024);
}
