// Certifiably optimal synchronization (SE-Sync: Rosen, Carlone, Bandeira and Leonard, IJRR
// 38(2–3), 2019, Alg. 1 and 2) of a SyncProblem (sync_problem.h):
// 1. The Riemannian staircase: minimize f(X) = tr(XᵀQX) over X ∈ St(d, r)ⁿ (blocks with
//    orthonormal rows), starting at rank r₀ from the given rotations padded with zeros.
//    Each rank is solved by a Riemannian trust region (Absil, Baker and Gallivan 2007) whose
//    steps come from truncated, preconditioned conjugate gradients (Steihaug–Toint) on the exact
//    Hessian 2P_X(S(X)·): second order, so it converges quadratically near the minimizer.
// 2. The certificate: X is a minimizer of the semidefinite relaxation when
//    λ_min(S(X)) ≥ −δ (then F* ≥ f(X) − δ·d·n, since tr(SZ) ≥ −δ tr Z = −δdn for every feasible Z).
//    It is tested by a sparse LDLᵀ of the data matrix (SyncProblem::TestCertificate), exact up
//    to rounding. δ = certificate_tolerance · f(X) / (dn), floored at 10⁻¹³‖K‖∞ (rounding in the
//    factorization), so that a certificate bounds the relative suboptimality of the relaxation by
//    certificate_tolerance.
// 3. Otherwise X is a saddle of the relaxation: the factorization's direction v of negative
//    curvature lifts it to rank r + 1, X₊ = [X | αv] with a backtracking α, and step 1 repeats.
// 4. Rounding (SyncProblem::Round) to SO(d)ⁿ and the optimal translations. The bound on the
//    rounded estimate's suboptimality is F(R̂, t̂) − (f(X) − δdn); 0 up to rounding when the
//    relaxation is exact (rank d).
#pragma once

#include <span>
#include <string_view>

#include "estimate/common/fields.h"
#include "estimate/solvers/sync_problem.h"

namespace mrloc {

// The truncated CG's preconditioner: data, SE-Sync's regularized Cholesky of the data matrix,
// factored once; curvature, (S(X) + μI)⁻¹ by a sparse factorization at every trust-region
// iteration (a Newton preconditioner; the data matrix's where S(X) + μI is not positive definite,
// μ = 10⁻⁶‖K‖∞); auto, data until a step needs more than 40 CG iterations, then curvature (on
// ill-conditioned graphs such as parking-garage the factorizations cost less than the iterations
// they save; on well-conditioned ones the data matrix's suffices).
enum class SyncPreconditioner { kAuto, kData, kCurvature };
inline constexpr std::string_view kSyncPreconditionerNames[] = {"auto", "data", "curvature"};
inline std::span<const std::string_view> EnumNames(SyncPreconditioner) { return kSyncPreconditionerNames; }

struct CertifiedOptions {
  int rank = 5;                 // r₀, the staircase's first rank (SE-Sync's 5), at least d
  int max_rank = 10;            // the staircase gives up, uncertified, beyond this rank
  // stop a rank's trust region after an interior step whose predicted decrease (of the exact
  // Hessian's quadratic model) is ≤ this·f: the gap to the rank's minimizer, relative
  double gradient_tolerance = 1e-10;
  int max_iterations = 300;     // trust-region iterations per rank
  int max_inner_iterations = 2000;  // conjugate-gradient iterations per trust-region step
  // δ relative to f(X)/(dn): a certificate bounds the relaxation's relative suboptimality by it
  double certificate_tolerance = 1e-7;
  SyncPreconditioner preconditioner = SyncPreconditioner::kAuto;  // auto | data | curvature (above)

  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("rank", rank);
    v("max_rank", max_rank);
    v("gradient_tolerance", gradient_tolerance);
    v("max_iterations", max_iterations);
    v("max_inner_iterations", max_inner_iterations);
    v("certificate_tolerance", certificate_tolerance);
    v("preconditioner", preconditioner);
  }
};

struct CertifiedResult {
  Eigen::MatrixXd Rt;              // the rounded rotations, dn×d, block i = R_iᵀ; node 0: I
  Eigen::MatrixXd t;               // their optimal translations, n×d; node 0: 0
  double initial_objective = 0;    // F at the start (the given rotations, optimal translations)
  double objective = 0;            // F(R̂, t̂), SE-Sync's objective of the rounded estimate
  double relaxation = 0;           // f(X) at the last staircase point
  bool certified = false;          // λ_min(S(X)) ≥ −δ was verified
  double delta = 0;                // the δ tested
  double lower_bound = 0;          // certified: f(X) − δdn ≤ F*; else 0
  double suboptimality_bound = 0;  // certified: objective − lower_bound ≥ F(R̂, t̂) − F*; else ∞
  double curvature = 0;            // the last failed test's vᵀS(X)v < −δ (‖v‖ = 1); 0 if none
  int rank = 0;                    // the rank of the last staircase point
  int escapes = 0;                 // saddles escaped (staircase steps)
  int iterations = 0;              // trust-region iterations, all ranks
  long inner_iterations = 0;       // conjugate-gradient iterations, all ranks
  double gradient_norm = 0;        // ‖grad f‖ at the last point
  bool converged = true;           // every rank's trust region met gradient_tolerance
};

// Rt0: the starting rotations (dn×d, block i = R_iᵀ), e.g. the chordal estimate.
CertifiedResult SolveCertified(const SyncProblem& problem, const Eigen::MatrixXd& Rt0,
                               const CertifiedOptions& options = {});

// One rank of the staircase from X (its trust region only; for tests and tools). Adds its
// iterations to *result.
Eigen::MatrixXd MinimizeOnStiefel(const SyncProblem& problem, Eigen::MatrixXd X, const CertifiedOptions& options,
                                  CertifiedResult* result);

}  // namespace mrloc
