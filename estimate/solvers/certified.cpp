#include "estimate/solvers/certified.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {

void CertifiedOptions::Validate() const {
  if (rank < 2) throw UsageError("certified: rank must be at least 2 (the dimension, at least)");
  if (max_rank < 2) throw UsageError("certified: max_rank must be at least the dimension");
  if (rank > max_rank) throw UsageError("certified: rank must not exceed max_rank");
  if (!(gradient_tolerance > 0)) throw UsageError("certified: gradient_tolerance must be > 0");
  if (max_iterations < 1 || max_inner_iterations < 1)
    throw UsageError("certified: max_iterations and max_inner_iterations must be >= 1");
  if (!(certificate_tolerance > 0) || !(certificate_tolerance < 1))
    throw UsageError("certified: certificate_tolerance must be in (0, 1)");
}

namespace {

double Inner(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) { return (A.array() * B.array()).sum(); }

// The tCG preconditioner: (S(X) + μI)⁻¹ through a factorization of the certificate matrix when
// that is positive definite (a Newton preconditioner), else the data matrix's (SE-Sync's).
struct Preconditioner {
  const SyncProblem& p;
  const SchurFactor* curvature = nullptr;
  Eigen::MatrixXd operator()(const Eigen::MatrixXd& X, const Eigen::MatrixXd& V) const {
    return curvature ? curvature->Solve(X, V) : p.Precondition(X, V);
  }
};

struct Step {
  Eigen::MatrixXd eta, Heta;
  int iterations = 0;
  bool boundary = false;
};

// Steihaug–Toint truncated CG for min ⟨g, η⟩ + ½⟨η, Hη⟩ over the tangent space, ‖η‖_{P⁻¹} ≤ Δ
// (Absil, Baker and Gallivan 2007, Alg. 2, preconditioned). Stops on the boundary, on negative
// curvature, or when ‖r‖ ≤ ‖g‖·min(κ, (‖g‖/g_ref)^θ) with κ = 0.1, θ = ½: superlinear as ‖g‖ → 0.
Step TruncatedCg(const SyncProblem& p, const Preconditioner& P, const Eigen::MatrixXd& X, const Eigen::MatrixXd& Lam,
                 const Eigen::MatrixXd& g, double g_ref, double Delta, int max_iterations) {
  Step s;
  s.eta = Eigen::MatrixXd::Zero(X.rows(), X.cols());
  s.Heta = s.eta;
  Eigen::MatrixXd r = g, z = P(X, r), delta = -z;
  double e_Pe = 0, e_Pd = 0, r_z = Inner(r, z), d_Pd = r_z;
  const double r0 = r.norm();
  const double target = r0 * std::min(0.1, std::sqrt(r0 / std::max(g_ref, r0)));
  for (; s.iterations < max_iterations; ++s.iterations) {
    const Eigen::MatrixXd Hd = p.Hessian(X, Lam, delta);
    const double dHd = Inner(delta, Hd);
    const double alpha = r_z / dHd;
    const double e_Pe_new = e_Pe + 2 * alpha * e_Pd + alpha * alpha * d_Pd;
    if (!(dHd > 0) || e_Pe_new >= Delta * Delta) {
      const double tau = (-e_Pd + std::sqrt(std::max(0.0, e_Pd * e_Pd + d_Pd * (Delta * Delta - e_Pe)))) / d_Pd;
      s.eta += tau * delta;
      s.Heta += tau * Hd;
      s.boundary = true;
      ++s.iterations;
      return s;
    }
    s.eta += alpha * delta;
    s.Heta += alpha * Hd;
    e_Pe = e_Pe_new;
    r += alpha * Hd;
    if (r.norm() <= target) {
      ++s.iterations;
      return s;
    }
    z = P(X, r);
    const double r_z_old = r_z;
    r_z = Inner(r, z);
    const double beta = r_z / r_z_old;
    delta = -z + beta * delta;
    e_Pd = beta * (e_Pd + alpha * d_Pd);
    d_Pd = r_z + beta * beta * d_Pd;
  }
  return s;
}

// auto: a step that took more CG iterations than this switches to the curvature preconditioner
// (a factorization then costs less than the iterations it saves).
constexpr int kNewtonSwitch = 40;

// The stopping threshold on a step's predicted decrease at objective value f.
double GapThreshold(const SyncProblem& p, const CertifiedOptions& o, double f) {
  return o.gradient_tolerance * std::max(f, 1e-10 * p.DataNorm());
}

}  // namespace

Eigen::MatrixXd MinimizeOnStiefel(const SyncProblem& p, Eigen::MatrixXd X, const CertifiedOptions& o,
                                  CertifiedResult* result) {
  Eigen::MatrixXd QX = p.QProduct(X);
  double f = p.Objective(X);
  Eigen::MatrixXd g = p.Gradient(X, QX);
  const double g_ref = g.norm();
  double Delta = std::sqrt(std::max(f, 1e-10 * p.DataNorm()));
  const double Delta_max = 1e10 * Delta, Delta_min = 1e-14 * Delta;
  bool converged = false;
  SchurFactor curvature(p);
  bool newton = o.preconditioner == SyncPreconditioner::kCurvature;
  for (int it = 0; it < o.max_iterations; ++it) {
    if (g.norm() == 0 || f <= GapThreshold(p, o, 0)) {  // a critical point, or an exact fit
      converged = true;
      break;
    }
    const Eigen::MatrixXd Lam = p.Lambda(X, QX);
    Preconditioner P{p};
    if (newton && curvature.FactorCertificate(Lam, 1e-6 * p.DataNorm())) P.curvature = &curvature;
    const Step s = TruncatedCg(p, P, X, Lam, g, g_ref, Delta, o.max_inner_iterations);
    if (o.preconditioner == SyncPreconditioner::kAuto && s.iterations > kNewtonSwitch) newton = true;
    ++result->iterations;
    result->inner_iterations += s.iterations;
    Eigen::MatrixXd X_new = p.Retract(X, s.eta);
    const double f_new = p.Objective(X_new);
    const double model = -(Inner(g, s.eta) + 0.5 * Inner(s.eta, s.Heta));
    // ρ regularized against rounding in f − f_new near convergence (Manopt's, relative to f only:
    // its max(1, |f|) would accept increases when f is near 0).
    const double reg = 1e3 * std::numeric_limits<double>::epsilon() * std::abs(f);
    const double rho = (f - f_new + reg) / (model + reg);
    if (rho < 0.25) {
      Delta /= 4;
    } else if (rho > 0.75 && s.boundary) {
      Delta = std::min(2 * Delta, Delta_max);
    }
    // An interior step predicting a decrease below the tolerance: the quadratic model's minimum
    // (the exact Hessian's, to the CG's tolerance) is that close, so the minimizer is.
    const bool at_minimum = !s.boundary && model <= GapThreshold(p, o, f);
    if (rho > 0.1 && model > 0) {
      X = std::move(X_new);
      QX = p.QProduct(X);
      f = f_new;
      g = p.Gradient(X, QX);
    }
    if (at_minimum) {
      converged = true;
      break;
    }
    if (Delta < Delta_min) break;  // no step helps: stalled at rounding level
  }
  result->gradient_norm = g.norm();
  result->converged = result->converged && converged;
  return X;
}

CertifiedResult SolveCertified(const SyncProblem& p, const Eigen::MatrixXd& Rt0, const CertifiedOptions& o) {
  o.Validate();
  const int d = p.d();
  const long dn = static_cast<long>(d) * p.n();
  MRLOC_CHECK(Rt0.rows() == dn && Rt0.cols() == d, "starting rotations of " << Rt0.rows() << "×" << Rt0.cols());
  CertifiedResult res;
  res.initial_objective = SyncObjective(p.edges(), Rt0, p.Translations(Rt0));
  int r = std::max(o.rank, d);
  const int r_max = std::max(o.max_rank, r);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(dn, r);
  X.leftCols(d) = Rt0;
  X = p.Retract(X, Eigen::MatrixXd::Zero(dn, r));  // rows exactly orthonormal
  for (;;) {
    X = MinimizeOnStiefel(p, X, o, &res);
    const Eigen::MatrixXd QX = p.QProduct(X);
    const Eigen::MatrixXd Lam = p.Lambda(X, QX);
    res.relaxation = p.Objective(X);
    res.rank = r;
    res.delta = std::max(o.certificate_tolerance * res.relaxation / static_cast<double>(dn), 1e-13 * p.DataNorm());
    const CertificateTest test = p.TestCertificate(Lam, res.delta);
    if (test.positive) {
      res.certified = true;
      res.curvature = 0;
      break;
    }
    res.curvature = test.curvature;
    if (r >= r_max || test.v.size() == 0 || !(test.curvature < 0)) break;
    // Escape the saddle along v at rank r + 1: [X | 0] is critical, [0 | v] tangent there with
    // ½⟨V, Hess V⟩ = vᵀSv < 0, so f decreases for α small enough.
    Eigen::MatrixXd Xp = Eigen::MatrixXd::Zero(dn, r + 1), V = Xp;
    Xp.leftCols(r) = X;
    V.col(r) = test.v;
    double block_max = 0;
    for (long i = 0; i < p.n(); ++i) block_max = std::max(block_max, test.v.segment(d * i, d).norm());
    double alpha = 1 / block_max;
    Eigen::MatrixXd X_escape;
    for (int halvings = 0; halvings < 60; ++halvings, alpha /= 2) {
      Eigen::MatrixXd Xa = p.Retract(Xp, alpha * V);
      if (p.Objective(Xa) < res.relaxation) {
        X_escape = std::move(Xa);
        break;
      }
    }
    if (X_escape.size() == 0) break;  // no decrease found: report uncertified
    X = std::move(X_escape);
    ++r;
    ++res.escapes;
  }
  // Round, fix the gauge at node 0 (R₀ = I; t₀ = 0 already), and evaluate F term by term.
  Eigen::MatrixXd Rt = p.Round(X);
  const Eigen::MatrixXd R0 = Rt.topRows(d).transpose();
  Rt = Rt * R0;
  Rt.topRows(d).setIdentity();
  res.Rt = Rt;
  res.t = p.Translations(Rt);
  res.objective = SyncObjective(p.edges(), res.Rt, res.t);
  if (res.certified) {
    res.lower_bound = res.relaxation - res.delta * static_cast<double>(dn);
    res.suboptimality_bound = res.objective - res.lower_bound;
  } else {
    res.suboptimality_bound = std::numeric_limits<double>::infinity();
  }
  return res;
}

}  // namespace mrloc
