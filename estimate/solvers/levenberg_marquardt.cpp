#include "estimate/solvers/levenberg_marquardt.h"

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/linearization.h"
#include "estimate/solvers/arrow_solve.h"
#include "estimate/solvers/gradient_descent.h"

namespace mrloc {

namespace {
constexpr int kDenseMaxUnknowns = 6 * kArrowMaxNodes;  // 10 nodes
constexpr double kSecondOrderStep = 1e-2;               // m and rad, the largest component of δ
}  // namespace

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
  // The system at x and at the trial point: a Gauss–Newton trial is built once, and becomes the
  // current system if accepted (one edge evaluation per iteration instead of a cost and a build).
  // Small graphs (a D-RPGO local graph: 2–6 nodes) are solved densely: at 12–36 unknowns the sparse
  // pattern, ordering and symbolic work cost more than the dense Cholesky itself. A star (a local
  // graph) is solved by eliminating its leaves with 6×6 blocks (SolveArrow).
  const bool dense = 6 * n <= kDenseMaxUnknowns;
  const bool star = dense && IsStar(cost.edges());
  Eigen::VectorXd diag_add;  // dense: λ·diag(max(H_ii, 1e-12))
  NormalEquations at_x(cost, dense ? NormalEquations::Storage::kDense : NormalEquations::Storage::kSparse);
  NormalEquations at_trial = at_x;
  NormalEquations* ne = &at_x;
  NormalEquations* next = &at_trial;
  // The second-order terms (options.second_order) from the first step of at most
  // kSecondOrderStep on: far from a minimizer Newton's model may lead to another minimizer than
  // Gauss–Newton's and Algorithm 1's (drpgo at κ = 10, docs/estimators.md), near it both converge
  // to the same one.
  bool so = false;
  double f = ne->Build(*x);
  s.initial_cost = f;
  s.termination = Termination::kMaxIterations;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  Eigen::SparseMatrix<double> A;
  bool analyzed = false;
  Eigen::MatrixXd Ad;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd delta;
  NielsenDamping damping{o.initial_lambda};
  // Gauss–Newton until it stalls (two accepted steps in a row that fail to halve ‖grad f‖, as
  // on large-residual graphs where JᵀJ misses Σ rᵢ∇²rᵢ), then the exact Hessian.
  bool exact = false;
  int slow_steps = 0;
  std::vector<SE3> trial(x->size());
  std::vector<Vec6> grad_new;
  int solves = 0;
  while (true) {
    const double gnorm = ne->g().norm();
    if (gnorm <= std::max(o.epsilon, ne->gradient_rounding())) {  // ε, or as small as rounding allows
      s.termination = Termination::kGradientTolerance;
      break;
    }
    if (solves >= o.max_iterations) break;
    ++solves;
    bool solved = false;
    if (dense) diag_add = damping.lambda * ne->HDense().diagonal().cwiseMax(1e-12);  // as NormalEquations::Damped
    if (star) {
      solved = SolveArrow(ne->HDense(), diag_add, ne->g(), &delta);
    } else if (dense) {
      Ad = ne->HDense();  // the lower triangle, which is all LLT reads
      Ad.diagonal() += diag_add;
      llt.compute(Ad);
      solved = llt.info() == Eigen::Success;  // an indefinite exact Hessian fails: more damping
      if (solved) delta = llt.solve(-ne->g());
    } else {
      ne->Damped(damping.lambda, &A);
      if (!analyzed) {
        ldlt.analyzePattern(A);  // the pattern is the same at every iteration (same graph)
        analyzed = true;
      }
      ldlt.factorize(A);
      solved = ldlt.info() == Eigen::Success;
      if (solved) delta = ldlt.solve(-ne->g());
    }
    bool accepted = false;
    double f_accepted = 0;
    bool so_trial = so;  // the trial point's system has the second-order terms
    if (solved) {
      for (int u = 0; u < n; ++u) trial[u] = Retract((*x)[u], delta.segment<6>(6 * u));
      if (solver_detail::SameValues(*x, trial)) {
        s.termination = Termination::kNoProgress;  // below the resolution of the values
        break;
      }
      // The exact Hessian is built only for an accepted point (it costs 48 gradients per edge).
      so_trial = so || (o.second_order && delta.lpNorm<Eigen::Infinity>() <= kSecondOrderStep);
      const double f_new = exact ? cost.Cost(trial) : next->Build(trial, false, so_trial);
      // Decrease predicted by the model f + gᵀδ + ½δᵀHδ; on a star, from (H + λD)δ = −g:
      // δᵀHδ = −gᵀδ − δᵀλDδ, which saves the product H·δ.
      double predicted = 0;
      if (star) {
        predicted = 0.5 * (-ne->g().dot(delta) + delta.cwiseAbs2().dot(diag_add));
      } else {
        predicted = -(ne->g().dot(delta) + 0.5 * delta.dot(ne->HTimes(delta)));
      }
      f_accepted = f_new;
      if (solver_detail::WithinRounding(f, f_new, ne->rounding())) {
        // f cannot resolve this step: f − f_new ≈ −½δᵀ(g + g_new) (gradient_descent.h).
        double decrease = 0;
        if (exact) {
          cost.CostAndGradient(trial, &grad_new);
          for (int u = 0; u < n; ++u) {
            decrease -= 0.5 * delta.segment<6>(6 * u).dot(ne->g().segment<6>(6 * u) + grad_new[u]);
          }
        } else {
          decrease = -0.5 * delta.dot(ne->g() + next->g());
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
      if (exact) {
        f = ne->Build(*x, exact);
      } else {
        std::swap(ne, next);
        f = f_accepted;
        so = so_trial;
      }
      ++s.iterations;
      slow_steps = ne->g().norm() > 0.5 * gnorm ? slow_steps + 1 : 0;
      if (o.exact_hessian_fallback && !exact && slow_steps >= 2) {
        exact = true;
        f = ne->Build(*x, exact);
      }
    } else if (!damping.Reject()) {
      s.termination = Termination::kNoProgress;
      break;
    }
  }
  s.final_cost = f;
  s.final_gradient_norm = ne->g().norm();
  return s;
}

}  // namespace mrloc
