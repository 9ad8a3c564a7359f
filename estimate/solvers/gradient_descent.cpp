#include "estimate/solvers/gradient_descent.h"

#include <cmath>
#include <limits>

#include "estimate/common/error.h"

namespace mrloc {

void GradientDescentOptions::Validate() const {
  auto fail = [](const char* what) { throw UsageError(std::string("gradient descent: ") + what); };
  if (!(alpha > 0) || !std::isfinite(alpha)) fail("alpha must be > 0");
  if (!(beta > 0 && beta < 1)) fail("beta must be in (0, 1)");
  if (!(sigma > 0 && sigma < 1)) fail("sigma must be in (0, 1)");
  if (!(epsilon >= 0) || !std::isfinite(epsilon)) fail("epsilon must be >= 0");
  if (max_iterations < 0) fail("max_iterations must be >= 0");
  if (max_backtracks < 1) fail("max_backtracks must be >= 1");
}

bool solver_detail::WithinRounding(double f_old, double f_new, double rounding) {
  return std::abs(f_old - f_new) <=
         rounding + 64 * std::numeric_limits<double>::epsilon() * std::max(std::abs(f_old), std::abs(f_new));
}

bool solver_detail::SameValues(const std::vector<SE3>& a, const std::vector<SE3>& b) {
  for (std::size_t u = 0; u < a.size(); ++u) {
    if (a[u].translation() != b[u].translation() ||
        a[u].rotation().matrix() != b[u].rotation().matrix()) {
      return false;
    }
  }
  return true;
}

SolveSummary MinimizeGradientDescent(const PoseGraphCost& cost, std::vector<SE3>* x,
                                     const GradientDescentOptions& o) {
  SolveSummary s;
  std::vector<Vec6> grad, grad_new;
  std::vector<SE3> trial(x->size());
  double rounding = 0, rounding_new = 0, f_at_new = 0, grad_rounding_new = 0;
  bool have_new = false;
  double grad_rounding = 0;
  double f = cost.CostAndGradient(*x, &grad, &rounding, &grad_rounding);
  double gnorm = GradientNorm(grad);
  s.initial_cost = f;
  s.termination = Termination::kMaxIterations;
  while (true) {
    if (gnorm <= std::max(o.epsilon, grad_rounding)) {  // ε, or as small as rounding allows
      s.termination = Termination::kGradientTolerance;
      break;
    }
    if (s.iterations >= o.max_iterations) break;
    double eta = o.alpha;
    bool accepted = false;
    for (int n = 0; n < o.max_backtracks; ++n, eta *= o.beta) {
      for (std::size_t u = 0; u < x->size(); ++u) trial[u] = Retract((*x)[u], -eta * grad[u]);
      if (solver_detail::SameValues(*x, trial)) break;  // below the resolution of the values
      const double f_new = cost.Cost(trial);
      double decrease = f - f_new;
      have_new = false;
      if (solver_detail::WithinRounding(f, f_new, rounding)) {
        // f cannot resolve this step: take the decrease from the gradients at both ends
        // (trapezoid rule along the step), f − f_new ≈ (η/2)·gᵀ(g + g_new).
        f_at_new = cost.CostAndGradient(trial, &grad_new, &rounding_new, &grad_rounding_new);
        have_new = true;
        decrease = 0;
        for (std::size_t u = 0; u < grad.size(); ++u) decrease += grad[u].dot(grad[u] + grad_new[u]);
        decrease *= 0.5 * eta;
      }
      accepted = decrease >= o.sigma * eta * gnorm * gnorm;
      if (accepted) break;
    }
    if (!accepted) {
      s.termination = Termination::kNoProgress;
      break;
    }
    x->swap(trial);
    if (have_new) {  // the gradient at the new point is already known
      grad.swap(grad_new);
      f = f_at_new;
      rounding = rounding_new;
      grad_rounding = grad_rounding_new;
    } else {
      f = cost.CostAndGradient(*x, &grad, &rounding, &grad_rounding);
    }
    gnorm = GradientNorm(grad);
    ++s.iterations;
  }
  s.final_cost = f;
  s.final_gradient_norm = gnorm;
  return s;
}

}  // namespace mrloc
