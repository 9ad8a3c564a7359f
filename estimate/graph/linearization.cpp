#include "estimate/graph/linearization.h"

#include <map>

#include <Eigen/SparseCholesky>

namespace mrloc {

namespace {

// The edge cost's gradient [g_u; g_v] pulled back through the retraction at δ (eq. (6)): the
// rotation part of the perturbed node's local gradient times Jr(δ_R)ᵀ.
Eigen::Matrix<double, 12, 1> PulledBackGradient(const CostEdge& e, const SE3& x_u, const SE3& x_v,
                                                int j, double h) {
  Vec6 d = Vec6::Zero();
  d[j % 6] = h;
  const bool on_u = j < 6;
  const SE3 yu = on_u ? Retract(x_u, d) : x_u;
  const SE3 yv = on_u ? x_v : Retract(x_v, d);
  EdgeResidual res;
  EvaluateEdge(e, yu, yv, true, &res);
  const auto r = res.r.head(res.dim);
  Eigen::Matrix<double, 12, 1> g;
  g.head<6>() = res.J_u.topRows(res.dim).transpose() * r;
  g.tail<6>() = res.J_v.topRows(res.dim).transpose() * r;
  auto rot = g.segment<3>(on_u ? 3 : 9);
  rot = SO3::RightJacobian(d.tail<3>()).transpose() * Vec3(rot);
  return g;
}

}  // namespace

void ExactEdgeHessian(const CostEdge& e, const SE3& x_u, const SE3& x_v, Mat66* Huu, Mat66* Hvv,
                      Mat66* Hvu) {
  constexpr double h = 1e-3;
  Eigen::Matrix<double, 12, 12> H = Eigen::Matrix<double, 12, 12>::Zero();
  for (int j = (e.u == kGroundedIndex ? 6 : 0); j < (e.v == kGroundedIndex ? 6 : 12); ++j) {
    H.col(j) = (-PulledBackGradient(e, x_u, x_v, j, 2 * h) + 8 * PulledBackGradient(e, x_u, x_v, j, h) -
                8 * PulledBackGradient(e, x_u, x_v, j, -h) + PulledBackGradient(e, x_u, x_v, j, -2 * h)) /
               (12 * h);
  }
  if (e.u == kGroundedIndex) H.topRows<6>().setZero();
  if (e.v == kGroundedIndex) H.bottomRows<6>().setZero();
  H = 0.5 * (H + H.transpose()).eval();
  *Huu = H.topLeftCorner<6, 6>();
  *Hvv = H.bottomRightCorner<6, 6>();
  *Hvu = H.bottomLeftCorner<6, 6>();
}

void AddSecondOrderTerms(const CostEdge& e, const SE3& x_u, const SE3& x_v, const EdgeResidual& res, Mat66* Huu,
                         Mat66* Hvv, Mat66* Hvu) {
  if (e.whiten.size() > 0 || (e.bearing == BearingResidual::kAngle && std::holds_alternative<BearingMeasurement>(e.z)))
    return;
  const bool free_u = e.u != kGroundedIndex;  // the position and rotation terms all involve u
  const SE3& T_u = free_u ? x_u : e.fixed;
  const SE3& T_v = e.v == kGroundedIndex ? e.fixed : x_v;
  const Mat3 R_u = T_u.rotation().matrix();
  const Vec3 delta = T_v.translation() - T_u.translation();
  // y = Exp(φ_u)ᵀR_uᵀ(t_v + ρ_v − t_u − ρ_u) = y0 + d − φ_u×y0 − φ_u×d + ½φ_u×(φ_u×y0) + O(3),
  // d = R_uᵀ(ρ_v − ρ_u): wᵀ(second order) = φ_uᵀ[w]×d + ½φ_uᵀAφ_u, A = ½(w y0ᵀ + y0 wᵀ) − (wᵀy0)I.
  auto position_terms = [&](const Vec3& w) {
    const Vec3 y0 = R_u.transpose() * delta;
    const Mat3 A = 0.5 * (w * y0.transpose() + y0 * w.transpose()) - w.dot(y0) * Mat3::Identity();
    const Mat3 M = SO3::Hat(w) * R_u.transpose();  // ∂²/∂φ_u∂ρ_v; −M for ρ_u
    Huu->block<3, 3>(3, 3) += A;
    Huu->block<3, 3>(3, 0) -= M;
    Huu->block<3, 3>(0, 3) -= M.transpose();
    Hvu->block<3, 3>(0, 3) += M.transpose();
  };
  // r_R = Log(R̂ᵀ Exp(−φ_u) R_uᵀR_v Exp(φ_v)) = r0 + Jr⁻¹(r0)(b − a − ½a×b) + O(‖r0‖‖·‖²),
  // a = R_uvᵀφ_u, b = φ_v (BCH); Jr⁻¹(r0)ᵀr0 = r0, so r0ᵀ(−½a×b) = ½φ_uᵀ R_uv [r0]× φ_v.
  auto rotation_terms = [&](const Vec3& r0) {
    const Mat3 R_uv = R_u.transpose() * T_v.rotation().matrix();
    Hvu->block<3, 3>(3, 3) += (0.5 * R_uv * SO3::Hat(r0)).transpose();
  };
  // w·‖t_v − t_u‖ has Hessian w(I − uuᵀ)/n in Δ = t_v − t_u: + on ρ_u² and ρ_v², − on ρ_vρ_u.
  auto norm_terms = [&](double w) {
    const double n = delta.norm();
    if (n == 0) return;
    const Vec3 u = delta / n;
    const Mat3 N = w * (Mat3::Identity() - u * u.transpose()) / n;
    Huu->block<3, 3>(0, 0) += N;
    Hvv->block<3, 3>(0, 0) += N;
    Hvu->block<3, 3>(0, 0) -= N;
  };
  std::visit(
      [&](const auto& z) {
        using Z = std::decay_t<decltype(z)>;
        if constexpr (std::is_same_v<Z, PoseMeasurement>) {
          if (!free_u) return;
          position_terms(res.r.head<3>());
          rotation_terms(res.r.segment<3>(3));
        } else if constexpr (std::is_same_v<Z, OrientationMeasurement>) {
          if (free_u) rotation_terms(res.r.head<3>());
        } else if constexpr (std::is_same_v<Z, PositionMeasurement>) {
          if (free_u) position_terms(res.r.head<3>());
        } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {  // y − τ̂‖Δ‖
          if (free_u) position_terms(res.r.head<3>());
          norm_terms(-z.tau_ij.dot(res.r.head<3>()));
        } else {  // ‖Δ‖ − d
          norm_terms(res.r[0]);
        }
      },
      e.z);
}

std::vector<Mat6> MarginalCovariances(const PoseGraphCost& cost, const std::vector<SE3>& x,
                                      const std::vector<int>& vars) {
  NormalEquations ne(cost);
  ne.Build(x);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt(ne.H());
  if (ldlt.info() != Eigen::Success) {
    // Information spanning more than double precision resolves (a known prior at 1e12 against
    // weak directions): a ridge of 1e-12 of the largest diagonal entry keeps the factorization
    // defined and changes no well-determined variance.
    Eigen::SparseMatrix<double> A = ne.H();
    double max_diag = 0;
    for (int i = 0; i < A.rows(); ++i) max_diag = std::max(max_diag, A.coeff(i, i));
    for (int i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += 1e-12 * max_diag;
    ldlt.compute(A);
  }
  MRLOC_CHECK(ldlt.info() == Eigen::Success, "information matrix not positive definite");
  const long n = ne.H().rows();
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, 6 * static_cast<long>(vars.size()));
  for (std::size_t i = 0; i < vars.size(); ++i) E.block<6, 6>(6 * vars[i], 6 * static_cast<long>(i)).setIdentity();
  const Eigen::MatrixXd X = ldlt.solve(E);
  std::vector<Mat6> out;
  for (std::size_t i = 0; i < vars.size(); ++i)
    out.push_back(XiCovariance(x[vars[i]], X.block<6, 6>(6 * vars[i], 6 * static_cast<long>(i))));
  return out;
}

Mat6 XiCovariance(const SE3& x, const Mat6& P_delta) {
  const Mat6 A = RotationBlockDiag(x.rotation().matrix().transpose());  // ξ = A δ: ρ = Rᵀδ_t
  const Mat6 P = A * P_delta * A.transpose();
  return 0.5 * (P + P.transpose());
}

Mat6 CiMarginalCovariance(const PoseGraphCost& cost, const std::vector<SE3>& x, int var,
                          const std::vector<int>& group, std::vector<double>* omega, std::span<const double> given) {
  MRLOC_CHECK(group.size() == cost.edges().size(), group.size() << " groups for " << cost.edges().size() << " edges");
  const long n = 6 * static_cast<long>(cost.num_nodes());
  // Each edge's whitened Jacobian, scattered into the variables' columns.
  std::vector<Eigen::MatrixXd> A;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (const CostEdge& e : cost.edges()) {
    EdgeResidual r;
    EvaluateEdge(e, ValueU(e, x), ValueV(e, x), true, &r);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(r.dim, n);
    if (e.u != kGroundedIndex) a.middleCols<6>(6 * e.u) = r.J_u.topRows(r.dim);
    if (e.v != kGroundedIndex) a.middleCols<6>(6 * e.v) += r.J_v.topRows(r.dim);
    H += a.transpose() * a;
    A.push_back(std::move(a));
  }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
  if (ldlt.info() != Eigen::Success) {  // as MarginalCovariances: a ridge for known priors at 1e12
    H.diagonal().array() += 1e-12 * H.diagonal().maxCoeff();
    ldlt.compute(H);
  }
  MRLOC_CHECK(ldlt.info() == Eigen::Success, "information matrix not positive definite");
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, 6);
  E.middleRows<6>(6 * var).setIdentity();
  const Eigen::MatrixXd M = ldlt.solve(E).transpose();  // 6 × n: var's rows of H⁻¹
  std::map<int, Mat6> S;  // group → M S_g Mᵀ
  Mat6 P = Mat6::Zero();
  for (std::size_t e = 0; e < A.size(); ++e) {
    const Eigen::MatrixXd MA = M * A[e].transpose();
    const Mat6 term = MA * MA.transpose();
    if (group[e] >= 0) {
      auto [it, inserted] = S.try_emplace(group[e], Mat6::Zero());
      it->second += term;
    } else {
      P += term;
    }
  }
  double total = 0;
  for (const auto& [g, T] : S) total += std::sqrt(std::max(T.trace(), 0.0));
  if (omega) omega->clear();
  MRLOC_CHECK(given.empty() || given.size() == S.size(), given.size() << " ω for " << S.size() << " groups");
  std::size_t i = 0;
  for (const auto& [g, T] : S) {
    const double w = !given.empty() ? given[i++]
                     : total > 0   ? std::sqrt(std::max(T.trace(), 0.0)) / total
                                   : 1.0 / static_cast<double>(S.size());
    if (omega) omega->push_back(w);
    if (w > 0) P += T / w;
  }
  return XiCovariance(x[var], P);
}

}  // namespace mrloc
