#include "model/track/nelder_mead.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <vector>

namespace hf::track {

NelderMeadResult nelder_mead(const std::function<double(const Eigen::VectorXd&)>& f,
                             const Eigen::VectorXd& x0, const Eigen::VectorXd& step,
                             const NelderMeadOptions& o) {
  assert(x0.size() >= 1 && step.size() == x0.size());
  const int n = static_cast<int>(x0.size());
  std::vector<Eigen::VectorXd> v(n + 1, x0);
  std::vector<double> fv(n + 1);
  int evals = 0;
  auto eval = [&](const Eigen::VectorXd& x) {
    ++evals;
    double y = f(x);
    return std::isnan(y) ? std::numeric_limits<double>::infinity() : y;
  };
  for (int i = 0; i < n; ++i) v[i + 1][i] += step[i] != 0.0 ? step[i] : 1e-3;
  for (int i = 0; i <= n; ++i) fv[i] = eval(v[i]);

  std::vector<int> order(n + 1);
  bool converged = false;
  while (evals < o.max_evaluations) {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return fv[a] < fv[b]; });
    {
      std::vector<Eigen::VectorXd> v2(n + 1);
      std::vector<double> f2(n + 1);
      for (int i = 0; i <= n; ++i) v2[i] = v[order[i]], f2[i] = fv[order[i]];
      v.swap(v2);
      fv.swap(f2);
    }
    double fspread = std::abs(fv[n] - fv[0]);
    double xspread = 0.0;
    for (int i = 1; i <= n; ++i)
      xspread = std::max(xspread, (v[i] - v[0]).lpNorm<Eigen::Infinity>());
    if (std::isfinite(fv[n]) && fspread <= o.f_tolerance && xspread <= o.x_tolerance) {
      converged = true;
      break;
    }
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) centroid += v[i];
    centroid /= n;

    Eigen::VectorXd xr = centroid + o.reflection * (centroid - v[n]);
    double fr = eval(xr);
    if (fr < fv[0]) {
      Eigen::VectorXd xe = centroid + o.reflection * o.expansion * (centroid - v[n]);
      double fe = eval(xe);
      if (fe < fr)
        v[n] = xe, fv[n] = fe;
      else
        v[n] = xr, fv[n] = fr;
      continue;
    }
    if (fr < fv[n - 1]) {
      v[n] = xr, fv[n] = fr;
      continue;
    }
    bool shrink = false;
    if (fr < fv[n]) {  // outside contraction
      Eigen::VectorXd xc = centroid + o.contraction * (xr - centroid);
      double fc = eval(xc);
      if (fc <= fr)
        v[n] = xc, fv[n] = fc;
      else
        shrink = true;
    } else {  // inside contraction
      Eigen::VectorXd xcc = centroid - o.contraction * (centroid - v[n]);
      double fcc = eval(xcc);
      if (fcc < fv[n])
        v[n] = xcc, fv[n] = fcc;
      else
        shrink = true;
    }
    if (shrink) {
      for (int i = 1; i <= n; ++i) {
        v[i] = v[0] + o.shrink * (v[i] - v[0]);
        fv[i] = eval(v[i]);
      }
    }
  }
  int best = static_cast<int>(std::min_element(fv.begin(), fv.end()) - fv.begin());
  return {v[best], fv[best], evals, converged};
}

}  // namespace hf::track
