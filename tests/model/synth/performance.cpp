// The realistic performance (issue 14) covers what a real capture does: the
// ranges of head motion and mouth opening, at the sequence's fps.
#include "model/synth/performance.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

using namespace hf::synth;

TEST_CASE(
    "realistic performance: head beyond +-10 degrees and +-15 mm, jaw wide open, frame 0 neutral",
    "[synth][performance]") {
  for (std::uint64_t seed : {3u, 4u}) {
    for (int frames : {120, 300}) {
      const std::vector<FrameState> p = make_performance(frames, seed, PerformanceKind::Real, 30.0);
      REQUIRE(static_cast<int>(p.size()) == frames);
      CHECK(p[0].expression.jaw == 0.0f);
      CHECK(p[0].pose.R.isIdentity());
      CHECK(p[0].pose.t.isZero());
      Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
      Eigen::Vector3f tlo = Eigen::Vector3f::Zero(), thi = Eigen::Vector3f::Zero();
      float jaw = 0, press = 0, blink = 0, fastest = 0;
      for (int f = 0; f < frames; ++f) {
        const Eigen::Vector3f ypr = yaw_pitch_roll_deg(p[f].pose.R);
        lo = lo.cwiseMin(ypr);
        hi = hi.cwiseMax(ypr);
        tlo = tlo.cwiseMin(p[f].pose.t);
        thi = thi.cwiseMax(p[f].pose.t);
        jaw = std::max(jaw, p[f].expression.jaw);
        press = std::max(press, p[f].expression.lip_press);
        blink = std::max(blink, p[f].expression.blink_left);
        if (f > 0) fastest = std::max(fastest, p[f].expression.jaw - p[f - 1].expression.jaw);
      }
      INFO("seed " << seed << ", " << frames << " frames");
      for (int k = 0; k < 3; ++k) {
        CHECK(lo[k] <= -10.0f);
        CHECK(hi[k] >= 10.0f);
        CHECK(tlo[k] <= -15.0f);
        CHECK(thi[k] >= 15.0f);
      }
      CHECK(jaw >= 2.3f);     // 23 degrees and more: lips about 60 mm apart
      CHECK(fastest > 0.2f);  // a wide opening takes a quarter of a second (2 degrees a frame)
      CHECK(press > 0.5f);
      CHECK(blink > 0.9f);
    }
  }
  // The angles read back are the ones a pose was made of.
  const Eigen::Vector3f ypr(11.f, -7.f, 4.f);
  CHECK((yaw_pitch_roll_deg(pose_from(ypr, Eigen::Vector3f::Zero()).R) - ypr).norm() < 1e-3f);
  // Deterministic for a seed, different for another.
  const auto a = make_performance(90, 5, PerformanceKind::Real, 30.0),
             b = make_performance(90, 5, PerformanceKind::Real, 30.0),
             c = make_performance(90, 6, PerformanceKind::Real, 30.0);
  CHECK(a[40].pose.t == b[40].pose.t);
  CHECK(a[40].pose.t != c[40].pose.t);
}
