#include "estimate/solvers/levenberg_marquardt.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/linearization.h"
#include "estimate/solvers/gradient_descent.h"

namespace mrloc {

void LevenbergMarquardtOptions::Validate() const {
  auto fail = [](const char* what) { throw UsageError(std::string("levenberg-marquardt: ") + what); };
  if (!(epsilon >= 0) || !std::isfinite(epsilon)) fail("epsilon must be >= 0");
  if (max_iterations < 0) fail("max_iterations must be >= 0");
  if (!(initial_lambda > 0) || !std::isfinite(initial_lambda)) fail("initial_lambda must be > 0");
}

SolveSummary MinimizeLevenbergMarquardt(const PoseGraphCost& cost, std::vector<SE3>* x,
                                        const LevenbergMarquardtOptions& o) {
  SolveSummary s;
  const int n = cost.num_nodes();
  NormalEquations ne(cost);
  double f = ne.Build(*x);
  s.initial_cost = f;
  s.termination = Termination::kMaxIterations;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  Eigen::SparseMatrix<double> A;
  bool analyzed = false;
  NielsenDamping damping{o.initial_lambda};
  // Gauss–Newton until it stalls (two accepted steps in a row that fail to halve ‖grad f‖, as
  // on large-residual graphs where JᵀJ misses Σ rᵢ∇²rᵢ), then the exact Hessian.
  bool exact = false;
  int slow_steps = 0;
  std::vector<SE3> trial(x->size());
  std::vector<Vec6> grad_new;
  int solves = 0;
  while (true) {
    const double gnorm = ne.g().norm();
    if (gnorm <= std::max(o.epsilon, ne.gradient_rounding())) {  // ε, or as small as rounding allows
      s.termination = Termination::kGradientTolerance;
      break;
    }
    if (solves >= o.max_iterations) break;
    ++solves;
    ne.Damped(damping.lambda, &A);
    if (!analyzed) {
      ldlt.analyzePattern(A);  // the pattern is the same at every iteration (same graph)
      analyzed = true;
    }
    ldlt.factorize(A);
    bool accepted = false;
    if (ldlt.info() == Eigen::Success) {
      const Eigen::VectorXd delta = ldlt.solve(-ne.g());
      for (int u = 0; u < n; ++u) trial[u] = Retract((*x)[u], delta.segment<6>(6 * u));
      if (solver_detail::SameValues(*x, trial)) {
        s.termination = Termination::kNoProgress;  // below the resolution of the values
        break;
      }
      const double f_new = cost.Cost(trial);
      // Decrease predicted by the Gauss–Newton model f + gᵀδ + ½δᵀHδ.
      const Eigen::VectorXd Hd = ne.H().selfadjointView<Eigen::Lower>() * delta;
      const double predicted = -(ne.g().dot(delta) + 0.5 * delta.dot(Hd));
      if (solver_detail::WithinRounding(f, f_new, ne.rounding())) {
        // f cannot resolve this step: f − f_new ≈ −½δᵀ(g + g_new) (gradient_descent.h).
        cost.CostAndGradient(trial, &grad_new);
        double decrease = 0;
        for (int u = 0; u < n; ++u) {
          decrease -= 0.5 * delta.segment<6>(6 * u).dot(ne.g().segment<6>(6 * u) + grad_new[u]);
        }
        accepted = decrease > 0 && predicted > 0;
        if (accepted) {
          // A good step the cost could not measure: relax the damping as for ρ ≈ 1, so that
          // weakly constrained directions are not left to crawl at rate λD/(λD + λ_min).
          damping.lambda = std::max(damping.lambda / 3, 1e-12);
          damping.nu = 2;
        }
      } else if (f_new < f && predicted > 0) {
        accepted = true;
        damping.Accept((f - f_new) / predicted);
      }
    }
    if (accepted) {
      x->swap(trial);
      f = ne.Build(*x, exact);
      ++s.iterations;
      slow_steps = ne.g().norm() > 0.5 * gnorm ? slow_steps + 1 : 0;
      if (o.exact_hessian_fallback && !exact && slow_steps >= 2) {
        exact = true;
        f = ne.Build(*x, exact);
      }
    } else if (!damping.Reject()) {
      s.termination = Termination::kNoProgress;
      break;
    }
  }
  s.final_cost = f;
  s.final_gradient_norm = ne.g().norm();
  return s;
}

}  // namespace mrloc
