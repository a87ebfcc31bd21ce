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

TEST_CASE("memory estimate: terms follow frames, texture size and resolution", "[reliability][memory]") {
  pca::BuildOptions p;
  p.memory_limit_bytes = std::size_t{64} << 30;  // the training data stay in memory
  p.modes = 10;
  pipeline::MemoryEstimate e = pipeline::estimate_build_memory(100, 1024, 1024, 10 << 20, 512, true, p);
  // Tracking: a uint8 pyramid (4/3 of the texture) per frame.
  CHECK(e.tracking == 100u * 1024 * 1024 * 4 / 3);
  // Training data: 100 frames x 4 floats x 512^2 texels.
  CHECK(e.store == 100u * 4 * 512 * 512 * 4);
  CHECK_FALSE(e.store_on_disk);
  CHECK(e.modes == 10u * 4 * 512 * 512 * 4);
  // One frame is independent of the number of frames: streamed.
  pipeline::MemoryEstimate e2 = pipeline::estimate_build_memory(1000, 1024, 1024, 10 << 20, 512, true, p);
  CHECK(e2.frame == e.frame);
  CHECK(e2.store == 10 * e.store);
  // With a tracks file nothing is tracked; over the limit the training data go to disk.
  p.memory_limit_bytes = std::size_t{1} << 30;
  pipeline::MemoryEstimate e3 = pipeline::estimate_build_memory(1000, 1024, 1024, 10 << 20, 1024, false, p);
  CHECK(e3.tracking == 0);
  CHECK(e3.store_on_disk);
  CHECK(e3.store == 0);
  CHECK(e3.total() < e2.total());
}

TEST_CASE("memory estimate: a build the machine cannot hold is refused before work, naming the numbers",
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
                      Catch::Contains("0.00 GiB are available") && Catch::Contains("lower --resolution"));
  CHECK_FALSE(fs::exists(tmp / "model"));
  // The same build with the machine's real free memory goes through and reports its estimate.
  o.available_memory_bytes = 0;
  pipeline::BuildSummary s = pipeline::build_model(d.scan, tmp / "model", o);
  CHECK(s.estimated_mib > 0);
  CHECK(fs::exists(tmp / "model" / "model.json"));
}
