// Algorithm 1 of Knuth & Barooah (2013): Riemannian gradient descent on (SO(3) × R³)ⁿ with the
// exponential map of eq. (6) and the Armijo step of eq. (7).
//
// Two printed slips are corrected here, as documented in docs/estimators.md:
// - the stopping test reads "until ‖grad f‖ > ε"; it is "until ‖grad f‖ ≤ ε";
// - eq. (7) moves along +grad f and compares with σ·η·‖grad f‖; mrloc moves along −grad f and
//   uses the usual Armijo rule f(p) − f(exp_p(−η grad f)) ≥ σ·η·‖grad f‖² (Absil et al. 2008,
//   Def. 4.2.2), which is invariant to the scale of f.
// Defaults (the paper gives none): α = 1, β = ½, σ = 0.3. With unit weights, orientation
// subgraphs have integer Hessian eigenvalues λ, and β = ½ hits η = 2/λ exactly, a step that
// flips that mode without shrinking it; with a small σ (1e-4) the other modes' decrease still
// passes the test and the iteration crawls (100,000 iterations on a local graph of 4 robots).
// σ = 0.3 rejects such steps whenever that mode matters; over 10 simulated sets of every type
// it needed 7× fewer iterations than σ = 1e-4, and every solve reached ε = 1e-10.
//
// Near convergence the decrease σ·η·‖grad f‖² falls below the rounding error of f, which is set
// by the residuals (cost.h), not by ε·f; f − f_new is then noise and could pass the test for an
// overshooting step (with α = 1, β = ½ and the integer Hessian eigenvalues of unit-weight
// orientation graphs, η = 2/λ flips a mode without shrinking it). Within that rounding, the
// decrease is taken from the gradients at both ends of the step, by the trapezoid rule
// f − f_new ≈ (η/2)·gᵀ(g + g_new), and the same Armijo test is applied to it. This is what lets
// the iteration reach ε = 1e-10. A step too small to change any value ends with kNoProgress.
#pragma once

#include <vector>

#include "estimate/common/fields.h"
#include "estimate/estimator.h"
#include "estimate/graph/cost.h"

namespace mrloc {

struct GradientDescentOptions {
  double alpha = 1.0;          // Armijo initial step α > 0 (eq. 7)
  double beta = 0.5;           // Armijo step shrink factor β ∈ (0, 1)
  double sigma = 0.3;          // Armijo sufficient-decrease constant σ ∈ (0, 1); why 0.3: below
  double epsilon = 1e-9;       // stop when ‖grad f‖ ≤ ε (paper's metric)
  int max_iterations = 100000; // stop after this many accepted steps
  int max_backtracks = 60;     // Armijo halvings before giving up (β⁶⁰ α ≈ 1e-18 α)

  // Throws UsageError naming the first bad field.
  void Validate() const;
  // The fields above, for config files and the values in effect (common/fields.h).
  void VisitFields(FieldVisitor& v) {
    v("epsilon", epsilon);
    v("max_iterations", max_iterations);
    v("alpha", alpha);
    v("beta", beta);
    v("sigma", sigma);
    v("max_backtracks", max_backtracks);
  }
};

namespace solver_detail {
// Whether two cost values differ by no more than `rounding` (PoseGraphCost::CostAndGradient)
// plus 64 ulp.
bool WithinRounding(double f_old, double f_new, double rounding);
// Whether a step left every value bit-identical.
bool SameValues(const std::vector<SE3>& a, const std::vector<SE3>& b);
}  // namespace solver_detail

// Minimizes `cost` from `x` (updated in place). Summary.robot is left 0.
SolveSummary MinimizeGradientDescent(const PoseGraphCost& cost, std::vector<SE3>* x,
                                     const GradientDescentOptions& options);

}  // namespace mrloc
