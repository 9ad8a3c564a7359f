#include "estimate/solvers/epgo_levenberg_marquardt.h"

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/noise.h"
#include "estimate/solvers/arrow_solve.h"
#include "estimate/solvers/levenberg_marquardt.h"

namespace mrloc {

void EpgoSolverOptions::Validate(const char* who) const {
  auto fail = [&](const char* what) { throw UsageError(std::string(who) + ": " + what); };
  if (!(epsilon >= 0) || !std::isfinite(epsilon)) fail("epsilon must be >= 0");
  if (!(function_tolerance >= 0) || !std::isfinite(function_tolerance)) fail("function_tolerance must be >= 0");
  if (max_iterations < 0) fail("max_iterations must be >= 0");
  if (!(initial_lambda > 0) || !std::isfinite(initial_lambda)) fail("initial_lambda must be > 0");
}

namespace {

// JᵀJ and Jᵀr at x, returning ½‖r‖²: H's lower triangle into *H (sparse) or, for small graphs,
// into *H_dense (dense, its upper triangle zero), whichever is given.
double Linearize(const EpgoCost& cost, const std::vector<QuatPose>& x, Eigen::SparseMatrix<double>* H,
                 Eigen::MatrixXd* H_dense, Eigen::VectorXd* g) {
  const int n = cost.num_nodes();
  std::vector<Eigen::Triplet<double>> trip;
  if (H) trip.reserve(cost.edges().size() * 3 * 36 + 36 * static_cast<std::size_t>(n));
  if (H_dense) H_dense->setZero(6 * n, 6 * n);
  g->setZero(6 * n);
  auto block = [&](int a, int b, const Eigen::Matrix<double, 6, 6>& B) {  // a >= b: lower
    if (H_dense) {
      if (a == b) H_dense->block<6, 6>(6 * a, 6 * a).triangularView<Eigen::Lower>() += B;
      else H_dense->block<6, 6>(6 * a, 6 * b) += B;
      return;
    }
    for (int c = 0; c < 6; ++c)
      for (int r = 0; r < 6; ++r)
        if (a != b || r >= c) trip.emplace_back(6 * a + r, 6 * b + c, B(r, c));
  };
  if (H) {
    for (int u = 0; u < n; ++u) block(u, u, Eigen::Matrix<double, 6, 6>::Zero());  // every node's pattern
  }
  double f = 0;
  EpgoResidual res;
  for (const EpgoEdge& e : cost.edges()) {
    EvaluateEpgoEdge(e, e.u == kGroundedIndex ? e.fixed : x[e.u], e.v == kGroundedIndex ? e.fixed : x[e.v], true,
                     &res);
    const auto r = res.r.head(res.dim);
    const auto Ju = res.J_u.topRows(res.dim);
    const auto Jv = res.J_v.topRows(res.dim);
    f += 0.5 * r.squaredNorm();
    if (e.u != kGroundedIndex) {
      g->segment<6>(6 * e.u) += Ju.transpose() * r;
      block(e.u, e.u, Ju.transpose() * Ju);
    }
    if (e.v != kGroundedIndex) {
      g->segment<6>(6 * e.v) += Jv.transpose() * r;
      block(e.v, e.v, Jv.transpose() * Jv);
    }
    if (e.u != kGroundedIndex && e.v != kGroundedIndex) {
      if (e.u > e.v) block(e.u, e.v, Ju.transpose() * Jv);
      else block(e.v, e.u, Jv.transpose() * Ju);
    }
  }
  if (H) {
    H->resize(6 * n, 6 * n);
    H->setFromTriplets(trip.begin(), trip.end());
  }
  return f;
}

}  // namespace

SolveSummary MinimizeEpgo(EpgoCost* cost, std::vector<QuatPose>* x, const EpgoSolverOptions& o) {
  MRLOC_CHECK(static_cast<int>(x->size()) == cost->num_nodes(), "values size");
  cost->AlignSigns(*x);
  SolveSummary s;
  const int n = cost->num_nodes();
  // A D-EPGO local graph (below 60 unknowns) is built and solved densely, as in
  // MinimizeLevenbergMarquardt: the sparse pattern and symbolic work dominate there; a star by
  // SolveArrow (arrow_solve.h).
  const bool dense = 6 * n <= 6 * kArrowMaxNodes;
  const bool star = dense && IsStar(cost->edges());
  Eigen::SparseMatrix<double> H;
  Eigen::MatrixXd H_dense;  // lower triangle
  Eigen::VectorXd g;
  auto linearize = [&](const std::vector<QuatPose>& at) {
    return dense ? Linearize(*cost, at, nullptr, &H_dense, &g) : Linearize(*cost, at, &H, nullptr, &g);
  };
  double f = linearize(*x);
  s.initial_cost = f;
  s.termination = Termination::kMaxIterations;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  bool analyzed = false;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::MatrixXd A_dense;
  Eigen::VectorXd delta, diag_add;
  NielsenDamping damping{o.initial_lambda};
  std::vector<QuatPose> trial(x->size());
  int solves = 0;
  while (true) {
    if (g.norm() <= o.epsilon) {
      s.termination = Termination::kGradientTolerance;
      break;
    }
    if (solves >= o.max_iterations) break;
    ++solves;
    // Damping relative to the diagonal, with a floor for directions no edge constrains.
    bool solved = false;
    if (dense) {
      const double max_diag = H_dense.diagonal().maxCoeff();
      diag_add = damping.lambda * H_dense.diagonal().cwiseMax(1e-12 * max_diag);
      if (star) {
        solved = SolveArrow(H_dense, diag_add, g, &delta);
      } else {
        A_dense = H_dense;
        A_dense.diagonal() += diag_add;
        llt.compute(A_dense);  // reads the lower triangle
        solved = llt.info() == Eigen::Success;
        if (solved) delta = llt.solve(-g);
      }
    } else {
      Eigen::SparseMatrix<double> A = H;
      double max_diag = 0;
      for (int i = 0; i < A.rows(); ++i) max_diag = std::max(max_diag, A.coeff(i, i));
      for (int i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += damping.lambda * std::max(A.coeff(i, i), 1e-12 * max_diag);
      if (!analyzed) {
        ldlt.analyzePattern(A);
        analyzed = true;
      }
      ldlt.factorize(A);
      solved = ldlt.info() == Eigen::Success;
      if (solved) delta = ldlt.solve(-g);
    }
    bool accepted = false;
    double f_new = f;
    if (solved) {
      for (int u = 0; u < n; ++u) trial[u] = Plus((*x)[u], delta.segment<6>(6 * u));
      f_new = cost->Cost(trial);
      const Eigen::VectorXd Hd =
          dense ? Eigen::VectorXd(H_dense.selfadjointView<Eigen::Lower>() * delta) : Eigen::VectorXd(H.selfadjointView<Eigen::Lower>() * delta);
      const double predicted = -(g.dot(delta) + 0.5 * delta.dot(Hd));
      if (f_new < f && predicted > 0) {
        accepted = true;
        damping.Accept((f - f_new) / predicted);
      }
    }
    if (accepted) {
      x->swap(trial);
      const double decrease = f - f_new;
      f = linearize(*x);
      ++s.iterations;
      if (decrease <= o.function_tolerance * f_new) {
        s.termination = Termination::kFunctionTolerance;
        break;
      }
    } else if (!damping.Reject()) {
      s.termination = Termination::kNoProgress;
      break;
    }
  }
  s.final_cost = f;
  s.final_gradient_norm = g.norm();
  return s;
}

EpgoEdge ScaledEpgoEdge(EpgoEdge e, double w) {
  if (e.W.size() == 0) {
    const int d = EpgoErrorDim(TypeOf(e.z));
    e.W = EpgoWeight::Identity(d, d);
  }
  e.W *= std::sqrt(w);
  return e;
}

RobustResult MinimizeRobustEpgo(const EpgoCost& cost, std::span<const char> robust, std::vector<QuatPose>* x,
                                const RobustOptions& o, const EpgoSolverOptions& options) {
  const std::size_t n = cost.edges().size();
  MRLOC_CHECK(robust.size() == n, "robust mask of " << robust.size() << " for " << n << " edges");
  EpgoCost aligned = cost;  // signs aligned to *x after every solve, for the residuals
  RobustProblem p{robust, std::vector<double>(n, 1), {}, {}};
  InlierThreshold threshold(o);
  for (std::size_t e = 0; e < n; ++e)
    if (robust[e]) p.c2[e] = threshold.Of(cost.edges()[e].W.size() != 0, TangentDim(TypeOf(cost.edges()[e].z)));
  p.squared_residual = [&](std::size_t e) {
    const EpgoEdge& c = aligned.edges()[e];
    EpgoResidual r;
    EvaluateEpgoEdge(c, c.u == kGroundedIndex ? c.fixed : (*x)[c.u], c.v == kGroundedIndex ? c.fixed : (*x)[c.v],
                     false, &r);
    return r.r.head(r.dim).squaredNorm();
  };
  p.solve = [&](const std::vector<double>* w, int max_iterations) {
    std::vector<EpgoEdge> edges;
    for (std::size_t e = 0; e < n; ++e) {
      if (w && (*w)[e] <= 0) continue;
      edges.push_back(w && (*w)[e] < 1 ? ScaledEpgoEdge(cost.edges()[e], (*w)[e]) : cost.edges()[e]);
    }
    EpgoCost c(cost.num_nodes(), std::move(edges));
    EpgoSolverOptions capped = options;
    if (max_iterations > 0) capped.max_iterations = max_iterations;
    const SolveSummary s = MinimizeEpgo(&c, x, capped);
    aligned.AlignSigns(*x);
    return s;
  };
  return MinimizeRobustProblem(p, o);
}

}  // namespace mrloc
