// Riemannian Levenberg–Marquardt on (SO(3) × R³)ⁿ for the same cost and retraction as
// Algorithm 1 (cost.h): it solves (H + λ·diag(H)) δ = −Jᵀr, H = JᵀJ (with second_order, plus
// Σ r∇²r), by a sparse Cholesky factorization (a dense one below 60 unknowns, 6×6 blocks on a
// star), retracts with eq. (6), and stops at the same test ‖grad f‖ ≤ ε. It reaches the
// critical points Algorithm 1 reaches, quadratically instead of linearly, which is what makes
// centralized re-solves of G(k) practical: gradient descent needs O(κ) iterations and the
// condition number κ of G(k) grows with the square of the chain length k.
//
// λ follows Nielsen's rule (Madsen, Nielsen & Tingleff 2004, eq. 3.14). As in gradient_descent.h,
// a step whose cost change is within rounding is accepted if it reduces ‖grad f‖.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "estimate/common/fields.h"
#include "estimate/estimator.h"
#include "estimate/graph/cost.h"

namespace mrloc {

struct LevenbergMarquardtOptions {
  double epsilon = 1e-9;          // stop when ‖grad f‖ ≤ ε (paper's metric)
  int max_iterations = 200;       // stop after this many linear solves
  double initial_lambda = 1e-4;   // initial damping λ, relative to diag(JᵀJ)
  // Switch from JᵀJ to the exact Hessian when Gauss–Newton stalls, for large-residual graphs.
  // Whitened residuals are O(1) at the optimum, so JᵀJ is the Fisher information there and the
  // switch (each edge's Hessian by differences, 48 evaluations) only costs: weighted callers
  // turn it off. Not a config key: the caller's weighting decides it.
  bool exact_hessian_fallback = true;
  // H = JᵀJ + Σ r∇²r to O(‖r_R‖²) (AddSecondOrderTerms, linearization.h) instead of JᵀJ, for
  // unweighted graphs: Newton's quadratic convergence where Gauss–Newton's is linear at a rate
  // of the residuals' size (a D-RPGO local solve: 4 iterations instead of 6–7). Not a config key.
  bool second_order = false;

  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("epsilon", epsilon);
    v("max_iterations", max_iterations);
    v("initial_lambda", initial_lambda);
  }
};

// Nielsen's damping rule (Madsen, Nielsen & Tingleff 2004, eq. 3.14), shared by this solver and
// EPGO's (epgo_levenberg_marquardt.h).
struct NielsenDamping {
  double lambda = LevenbergMarquardtOptions{}.initial_lambda;
  double nu = 2;
  // An accepted step whose gain ratio (actual over predicted decrease) is rho.
  void Accept(double rho) {
    lambda *= std::max(1.0 / 3, 1 - std::pow(2 * rho - 1, 3));
    nu = 2;
  }
  // A rejected step: more damping. False once λ > 1e16, where no step decreases f.
  bool Reject() {
    lambda *= nu;
    nu *= 2;
    return lambda <= 1e16;
  }
};

SolveSummary MinimizeLevenbergMarquardt(const PoseGraphCost& cost, std::vector<SE3>* x,
                                        const LevenbergMarquardtOptions& options);

}  // namespace mrloc
