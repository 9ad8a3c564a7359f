#include "estimate/graph/epgo_cost.h"

#include <algorithm>
#include <cmath>

#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {

namespace {

using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;

Vec4 Coeffs(const Eigen::Quaterniond& q) { return Vec4(q.w(), q.x(), q.y(), q.z()); }

// p ⊗ q = L(p)·q and p ⊗ q = R(q)·p, on [w; x, y, z].
Mat4 LeftMul(const Eigen::Quaterniond& p) {
  Mat4 M;
  M(0, 0) = p.w();
  M.block<1, 3>(0, 1) = -p.vec().transpose();
  M.block<3, 1>(1, 0) = p.vec();
  M.block<3, 3>(1, 1) = p.w() * Mat3::Identity() + SO3::Hat(p.vec());
  return M;
}
Mat4 RightMul(const Eigen::Quaterniond& q) {
  Mat4 M;
  M(0, 0) = q.w();
  M.block<1, 3>(0, 1) = -q.vec().transpose();
  M.block<3, 1>(1, 0) = q.vec();
  M.block<3, 3>(1, 1) = q.w() * Mat3::Identity() - SO3::Hat(q.vec());
  return M;
}

// Rows `row0..row0+3` of g and J for the rotation error q_u⁻¹ ⊗ q_v ⊗ q̂⁻¹ − 1. With q_v ← q_v⊗δq,
// δq ≈ [1; δ_v]: dp = L(q_u⁻¹⊗q_v) R(q̂⁻¹) [0; δ_v]; with q_u ← q_u⊗δq: p ← δq⁻¹⊗p, dp = −R(p)[0; δ_v].
void RotationError(const Eigen::Quaterniond& q_u, const Eigen::Quaterniond& q_v, const Eigen::Quaterniond& q_hat,
                   bool jac, int row0, EpgoResidual* out) {
  const Eigen::Quaterniond a = q_u.conjugate() * q_v;
  const Eigen::Quaterniond p = a * q_hat.conjugate();
  out->r.segment<4>(row0) = Coeffs(p) - Vec4(1, 0, 0, 0);
  if (!jac) return;
  out->J_v.block<4, 3>(row0, 3) = (LeftMul(a) * RightMul(q_hat.conjugate())).rightCols<3>();
  out->J_u.block<4, 3>(row0, 3) = -RightMul(p).rightCols<3>();
}

// y = C(q_u)ᵀ(t_v − t_u) and its Jacobians (3 × 6 each): dy/dδ_t,v = Cᵀ, dy/dδ_t,u = −Cᵀ and, with
// C(q_u⊗δq) ≈ C(I + 2[δ_v]×), dy/dδ_v,u = 2[y]×.
struct Relative {
  Vec3 y;
  Eigen::Matrix<double, 3, 6> J_u = Eigen::Matrix<double, 3, 6>::Zero();
  Eigen::Matrix<double, 3, 6> J_v = Eigen::Matrix<double, 3, 6>::Zero();
};
Relative RelativePosition(const QuatPose& u, const QuatPose& v) {
  Relative rel;
  const Mat3 Ct = u.q.toRotationMatrix().transpose();
  rel.y = Ct * (v.t - u.t);
  rel.J_v.leftCols<3>() = Ct;
  rel.J_u.leftCols<3>() = -Ct;
  rel.J_u.rightCols<3>() = 2 * SO3::Hat(rel.y);
  return rel;
}

}  // namespace

QuatPose QuatPose::FromSE3(const SE3& T) { return {T.rotation().ToQuaternion(), T.translation()}; }

SE3 QuatPose::ToSE3() const { return SE3(SO3::FromQuaternion(q), t); }

QuatPose Plus(const QuatPose& x, const Vec6& delta) {
  Vec3 dv = delta.tail<3>();
  const double n2 = dv.squaredNorm();
  if (n2 > 1) dv /= std::sqrt(n2);
  const Eigen::Quaterniond dq(std::sqrt(std::max(0.0, 1 - dv.squaredNorm())), dv.x(), dv.y(), dv.z());
  return {(x.q * dq).normalized(), x.t + delta.head<3>()};
}

QuatPose Compose(const QuatPose& x, const SE3& U) {
  Eigen::Quaterniond qU = U.rotation().ToQuaternion();
  return {(x.q * qU).normalized(), x.t + x.q.toRotationMatrix() * U.translation()};
}

int EpgoErrorDim(MeasurementType type) {
  switch (type) {
    case MeasurementType::kPose: return 7;
    case MeasurementType::kOrientation: return 4;
    case MeasurementType::kDistance: return 1;
    default: return 3;
  }
}

void EvaluateEpgoEdge(const EpgoEdge& e, const QuatPose& x_u_in, const QuatPose& x_v_in, bool jac,
                      EpgoResidual* out) {
  const QuatPose& x_u = e.u == kGroundedIndex ? e.fixed : x_u_in;
  const QuatPose& x_v = e.v == kGroundedIndex ? e.fixed : x_v_in;
  const int d = EpgoErrorDim(TypeOf(e.z));
  out->dim = d;
  out->r.setZero();
  if (jac) {
    out->J_u.setZero();
    out->J_v.setZero();
  }
  std::visit(
      [&](const auto& z) {
        using Z = std::decay_t<decltype(z)>;
        if constexpr (std::is_same_v<Z, PoseMeasurement> || std::is_same_v<Z, OrientationMeasurement>) {
          RotationError(x_u.q, x_v.q, e.q_hat, jac, 0, out);
          if constexpr (std::is_same_v<Z, PoseMeasurement>) {
            const Relative rel = RelativePosition(x_u, x_v);
            out->r.segment<3>(4) = rel.y - z.T_ij.translation();
            if (jac) {
              out->J_u.block<3, 6>(4, 0) = rel.J_u;
              out->J_v.block<3, 6>(4, 0) = rel.J_v;
            }
          }
        } else if constexpr (std::is_same_v<Z, PositionMeasurement>) {
          const Relative rel = RelativePosition(x_u, x_v);
          out->r.head<3>() = rel.y - z.t_ij;
          if (jac) {
            out->J_u.topRows<3>() = rel.J_u;
            out->J_v.topRows<3>() = rel.J_v;
          }
        } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {
          const Relative rel = RelativePosition(x_u, x_v);
          const double n = rel.y.norm();
          const Vec3 dir = n > 0 ? Vec3(rel.y / n) : Vec3::Zero();
          out->r.head<3>() = dir - z.tau_ij;
          if (jac && n > 0) {
            const Mat3 P = (Mat3::Identity() - dir * dir.transpose()) / n;  // d(y/‖y‖)/dy
            out->J_u.topRows<3>() = P * rel.J_u;
            out->J_v.topRows<3>() = P * rel.J_v;
          }
        } else {
          const Vec3 delta = x_v.t - x_u.t;
          const double n = delta.norm();
          out->r[0] = n - z.d_ij;
          if (jac && n > 0) {
            out->J_v.block<1, 3>(0, 0) = delta.transpose() / n;
            out->J_u.block<1, 3>(0, 0) = -delta.transpose() / n;
          }
        }
      },
      e.z);
  if (e.u == kGroundedIndex && jac) out->J_u.setZero();
  if (e.v == kGroundedIndex && jac) out->J_v.setZero();
  if (e.W.size() > 0) {
    MRLOC_CHECK(e.W.cols() == d, "EPGO weight " << e.W.rows() << "x" << e.W.cols() << " for an error of " << d);
    const int m = static_cast<int>(e.W.rows());
    Eigen::Matrix<double, 7, 7> W = Eigen::Matrix<double, 7, 7>::Zero();
    W.topLeftCorner(m, d) = e.W;
    out->r = (W * out->r).eval();
    if (jac) {
      out->J_u = (W * out->J_u).eval();
      out->J_v = (W * out->J_v).eval();
    }
    out->dim = m;
  }
}

EpgoCost::EpgoCost(int num_nodes, std::vector<EpgoEdge> edges) : num_nodes_(num_nodes), edges_(std::move(edges)) {
  for (const EpgoEdge& e : edges_) {
    MRLOC_CHECK(e.u == kGroundedIndex || (e.u >= 0 && e.u < num_nodes_), "edge from " << e.u);
    MRLOC_CHECK(e.v == kGroundedIndex || (e.v >= 0 && e.v < num_nodes_), "edge to " << e.v);
    MRLOC_CHECK(e.u != e.v, "self edge on " << e.v);
  }
}

double EpgoCost::Cost(std::span<const QuatPose> x) const {
  MRLOC_CHECK(static_cast<int>(x.size()) == num_nodes_, "values size");
  double f = 0;
  EpgoResidual res;
  for (const EpgoEdge& e : edges_) {
    EvaluateEpgoEdge(e, e.u == kGroundedIndex ? e.fixed : x[e.u], e.v == kGroundedIndex ? e.fixed : x[e.v], false,
                     &res);
    f += 0.5 * res.r.head(res.dim).squaredNorm();
  }
  return f;
}

void AlignSign(EpgoEdge* e, const QuatPose& x_u, const QuatPose& x_v) {
  const MeasurementType type = TypeOf(e->z);
  if (type != MeasurementType::kPose && type != MeasurementType::kOrientation) return;
  const Eigen::Quaterniond& q_u = e->u == kGroundedIndex ? e->fixed.q : x_u.q;
  const Eigen::Quaterniond& q_v = e->v == kGroundedIndex ? e->fixed.q : x_v.q;
  if ((q_u.conjugate() * q_v * e->q_hat.conjugate()).w() < 0) e->q_hat.coeffs() = -e->q_hat.coeffs();
}

double EpgoResidualScale(const EpgoEdge& e, const QuatPose& x_u, const QuatPose& x_v) {
  const double w = e.W.size() > 0 ? e.W.cwiseAbs().rowwise().sum().maxCoeff() : 1.0;
  const QuatPose& a = e.u == kGroundedIndex ? e.fixed : x_u;
  const QuatPose& b = e.v == kGroundedIndex ? e.fixed : x_v;
  return w * (1 + a.t.norm() + b.t.norm() + MeasurementScale(e.z));
}

void EpgoCost::AlignSigns(std::span<const QuatPose> x) {
  MRLOC_CHECK(static_cast<int>(x.size()) == num_nodes_, "values size");
  for (EpgoEdge& e : edges_)
    AlignSign(&e, e.u == kGroundedIndex ? e.fixed : x[e.u], e.v == kGroundedIndex ? e.fixed : x[e.v]);
}

namespace {

// W for one edge under covariance weighting (epgo_cost.h): of the rotation part's six rows
// [g_xyz; g_t] (pose), or g_xyz (orientation), with g_w's weight the mean of g_xyz's.
EpgoWeight Weight(const Edge& e, const EpgoCostOptions& o) {
  const Covariance cov = WeightingCovariance(e, CostOptions{Weighting::kCovariance, BearingResidual::kAngle, o.known_prior_sigma});
  const Covariance L = SqrtInformation(cov);
  auto with_w = [](const Eigen::MatrixXd& W_rest, int xyz_cols) {
    // W_rest acts on the error without g_w; its first three columns are those of g_xyz.
    const double w = std::sqrt((W_rest.leftCols(xyz_cols).transpose() * W_rest.leftCols(xyz_cols)).trace() / 3);
    EpgoWeight W = EpgoWeight::Zero(W_rest.rows() + 1, W_rest.cols() + 1);
    W(0, 0) = w;
    W.bottomRightCorner(W_rest.rows(), W_rest.cols()) = W_rest;
    return W;
  };
  return std::visit(
      [&](const auto& z) -> EpgoWeight {
        using Z = std::decay_t<decltype(z)>;
        if constexpr (std::is_same_v<Z, PoseMeasurement>) {
          const Mat3 Rt = z.T_ij.rotation().matrix().transpose();
          Mat6 M = Mat6::Zero();  // ξ = [ρ; φ] = M·[g_xyz; g_t]
          M.block<3, 3>(0, 3) = -Rt;
          M.block<3, 3>(3, 0) = -2 * Rt;
          return with_w(L * M, 3);
        } else if constexpr (std::is_same_v<Z, OrientationMeasurement>) {
          return with_w(L * (-2 * z.R_ij.matrix().transpose()), 3);
        } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {
          return EpgoWeight(L * BearingBasis(z.tau_ij).transpose());
        } else {
          return EpgoWeight(L);
        }
      },
      e.z);
}

}  // namespace

EpgoEdge ToEpgoEdge(const Edge& edge, int u, int v, const EpgoCostOptions& options) {
  const CostEdge c = ToCostEdge(edge, u, v);
  EpgoEdge e;
  e.u = c.u;
  e.v = c.v;
  e.z = c.z;
  e.fixed = QuatPose::FromSE3(c.fixed);
  if (const auto* p = std::get_if<PoseMeasurement>(&c.z)) e.q_hat = p->T_ij.rotation().ToQuaternion();
  if (const auto* o = std::get_if<OrientationMeasurement>(&c.z)) e.q_hat = o->R_ij.ToQuaternion();
  if (options.weighting == Weighting::kCovariance) e.W = Weight(edge, options);
  return e;
}

EpgoGraphCost BuildEpgoCost(const MeasurementGraph& graph, const EpgoCostOptions& options) {
  const GraphCost unit = BuildCost(graph);  // the variables and the ends of every edge
  std::vector<EpgoEdge> edges;
  edges.reserve(graph.edges().size());
  for (std::size_t i = 0; i < graph.edges().size(); ++i) {
    const CostEdge& c = unit.cost.edges()[i];
    edges.push_back(ToEpgoEdge(graph.edges()[i], c.u, c.v, options));
  }
  return {EpgoCost(unit.cost.num_nodes(), std::move(edges)), unit.variable};
}

}  // namespace mrloc
