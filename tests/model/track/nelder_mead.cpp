#include "model/track/nelder_mead.h"

#include <catch2/catch.hpp>

using hf::track::nelder_mead;

TEST_CASE("nelder-mead: finds the minimum of the Rosenbrock function", "[track][nelder_mead]") {
  auto rosen = [](const Eigen::VectorXd& x) {
    return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
  };
  hf::track::NelderMeadOptions o;
  o.max_evaluations = 2000;
  o.f_tolerance = 1e-14;
  o.x_tolerance = 1e-8;
  auto r = nelder_mead(rosen, Eigen::Vector2d(-1.2, 1.0), Eigen::Vector2d(0.1, 0.1), o);
  CHECK(r.converged);
  CHECK(r.x[0] == Approx(1.0).margin(1e-4));
  CHECK(r.x[1] == Approx(1.0).margin(1e-4));
  CHECK(r.f < 1e-8);
  CHECK(r.evaluations <= 2000);
}

TEST_CASE("nelder-mead: minimises a shifted quadratic in 6 dimensions", "[track][nelder_mead]") {
  Eigen::VectorXd c(6);
  c << 0.5, -1.0, 2.0, 0.1, -0.3, 3.0;
  auto f = [&](const Eigen::VectorXd& x) {
    double s = 0;
    for (int i = 0; i < 6; ++i) s += (i + 1) * (x[i] - c[i]) * (x[i] - c[i]);
    return s;
  };
  hf::track::NelderMeadOptions o;
  o.max_evaluations = 5000;
  o.f_tolerance = 1e-16;
  o.x_tolerance = 1e-9;
  auto r = nelder_mead(f, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Constant(6, 0.5), o);
  CHECK((r.x - c).norm() < 1e-4);
}

TEST_CASE("nelder-mead: stays out of a forbidden region and respects the budget",
          "[track][nelder_mead]") {
  // Minimum of (x-2)^2 is at 2, but x > 1 is forbidden: the best reachable is near 1.
  auto f = [](const Eigen::VectorXd& x) {
    return x[0] > 1.0 ? std::numeric_limits<double>::infinity() : (x[0] - 2) * (x[0] - 2);
  };
  hf::track::NelderMeadOptions o;
  o.max_evaluations = 60;
  auto r = nelder_mead(f, Eigen::VectorXd::Constant(1, -3.0), Eigen::VectorXd::Constant(1, 1.0), o);
  CHECK(r.x[0] <= 1.0);
  CHECK(r.x[0] > 0.9);
  CHECK(r.evaluations <= 62);  // the last iteration may finish its own few calls
}
