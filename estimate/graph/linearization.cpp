#include "estimate/graph/linearization.h"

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

}  // namespace mrloc
