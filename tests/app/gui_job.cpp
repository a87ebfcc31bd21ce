// The app's one background-job type (app/gui/job.h): a result, a failure, a
// cancel, and what a job hands over while it runs.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>
#include <vector>

#include "app/session/job.h"
#include "model/core/error.h"

using hf::gui::Job;

namespace {

template <class J>
void wait_done(const J& job) {
  for (int i = 0; i < 5000 && !job.done(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  REQUIRE(job.done());
}

}  // namespace

TEST_CASE("gui job: the worker's result, progress and failure reach the caller", "[gui][job]") {
  Job<int> ok("sum");
  CHECK(ok.title() == "sum");
  ok.start([](const hf::Progress& p, Job<int>&) {
    p.step("adding", 0.5);
    return 41 + 1;
  });
  wait_done(ok);
  CHECK(ok.status().stage == "adding");
  CHECK(ok.status().fraction == 0.5);
  std::string error = "unset";
  const auto r = ok.take(&error);
  REQUIRE(r);
  CHECK(*r == 42);
  CHECK(error.empty());
  CHECK(!ok.take());  // taken once

  Job<int> bad("fails");
  bad.start([](const hf::Progress&, Job<int>&) -> int { throw hf::Error("frame 3: no mesh"); });
  wait_done(bad);
  CHECK(!bad.take(&error));
  CHECK(error == "frame 3: no mesh");
  CHECK(!bad.cancelled());
}

TEST_CASE("gui job: cancel stops the worker at its next progress step", "[gui][job]") {
  Job<int> job("long");
  std::atomic<int> steps{0};
  job.start([&](const hf::Progress& p, Job<int>&) {
    for (int i = 0; i < 100000; ++i) {
      p.step("working", i / 100000.0);
      ++steps;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    return 1;
  });
  while (steps < 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  job.cancel();
  CHECK(job.cancelling());
  wait_done(job);
  std::string error;
  CHECK(!job.take(&error));
  CHECK(error == "cancelled");
  CHECK(job.cancelled());
  CHECK(steps < 100000);
}

TEST_CASE("gui job: what the worker streams is seen before it is done", "[gui][job]") {
  using Streaming = Job<int, std::vector<int>>;
  Streaming job("layers");
  std::atomic<bool> go{false};
  job.start([&](const hf::Progress&, Streaming& j) {
    j.with_stream([](std::vector<int>& s) { s.push_back(7); });
    while (!go) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return 0;
  });
  std::vector<int> seen;
  while (seen.empty()) {
    seen = job.with_stream([](std::vector<int>& s) { return std::exchange(s, {}); });
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  CHECK(!job.done());
  CHECK(seen == std::vector<int>{7});
  go = true;
  wait_done(job);
  CHECK(job.take());
}

TEST_CASE("gui job: destroying a running job cancels and joins it", "[gui][job]") {
  std::atomic<bool> ended{false};
  {
    Job<int> job("dropped");
    job.start([&](const hf::Progress& p, Job<int>&) {
      struct Mark {
        std::atomic<bool>& e;
        ~Mark() { e = true; }
      } mark{ended};
      for (;;) {
        p.check_cancel();
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      return 0;
    });
  }
  CHECK(ended);
}
