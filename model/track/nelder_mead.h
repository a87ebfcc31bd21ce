#pragma once
// Downhill simplex (Nelder & Mead 1965) minimiser, as used by the paper to
// track hand-placed landmarks under a small local warp. Derivative-free;
// follows the standard coefficients and tie-breaking of Lagarias et al.,
// "Convergence properties of the Nelder-Mead simplex method in low
// dimensions", SIAM J. Optim. 9(1), 1998.
#include <Eigen/Core>
#include <functional>

namespace hf::track {

struct NelderMeadOptions {
  int max_evaluations = 400;  // hard cap on calls of f
  double f_tolerance = 1e-7;  // stop when max |f_i - f_best| over the simplex is below this ...
  double x_tolerance =
      1e-6;                 // ... and the simplex's largest edge from the best vertex is below this
  double reflection = 1.0;  // rho
  double expansion = 2.0;   // chi
  double contraction = 0.5;  // gamma
  double shrink = 0.5;       // sigma
};

struct NelderMeadResult {
  Eigen::VectorXd x;       // best point found
  double f = 0.0;          // f(x)
  int evaluations = 0;     // calls of f made
  bool converged = false;  // tolerances met before max_evaluations
};

// Minimises f over R^n, n = x0.size() >= 1, from the initial simplex
// {x0, x0 + step_i e_i}; `step` has n entries (a zero entry is replaced by
// 1e-3 so the simplex is never degenerate). f may return +inf to forbid a
// region (the simplex then contracts away from it).
NelderMeadResult nelder_mead(const std::function<double(const Eigen::VectorXd&)>& f,
                             const Eigen::VectorXd& x0, const Eigen::VectorXd& step,
                             const NelderMeadOptions& options = {});

}  // namespace hf::track
