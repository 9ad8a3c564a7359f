#include "estimate/graph/cost.h"

#include <cmath>
#include <limits>

#include "estimate/common/check.h"

namespace mrloc {

namespace {

// Rotation residual Log(R̂ᵀR_uᵀR_v) and its Jacobians: d/dδ_Rv = Jr⁻¹(r),
// d/dδ_Ru = −Jr⁻¹(r)·R_vᵀR_u.
void RotationResidual(const SO3& R_hat, const SO3& R_u, const SO3& R_v, int row, bool jac,
                      EdgeResidual* out) {
  const SO3 R_uv = R_u.Inverse() * R_v;
  const Vec3 r = (R_hat.Inverse() * R_uv).Log();
  out->r.segment<3>(row) = r;
  if (!jac) return;
  const Mat3 Jri = SO3::RightJacobianInverse(r);
  out->J_v.block<3, 3>(row, 3) = Jri;
  out->J_u.block<3, 3>(row, 3) = -Jri * R_uv.matrix().transpose();
}

// y = R_uᵀ(t_v − t_u). Writes the Jacobians of y into rows row..row+2:
// d/dt_v = R_uᵀ, d/dt_u = −R_uᵀ, d/dδ_Ru = hat(y).
Vec3 RelativePosition(const SE3& x_u, const SE3& x_v, int row, bool jac, EdgeResidual* out) {
  const Mat3 RuT = x_u.rotation().matrix().transpose();
  const Vec3 y = RuT * (x_v.translation() - x_u.translation());
  if (jac) {
    out->J_v.block<3, 3>(row, 0) = RuT;
    out->J_u.block<3, 3>(row, 0) = -RuT;
    out->J_u.block<3, 3>(row, 3) = SO3::Hat(y);
  }
  return y;
}

// (t_v − t_u)/‖t_v − t_u‖, or 0 where the positions coincide (documented in cost.h).
Vec3 Direction(const Vec3& delta, double norm) {
  return norm > 0 ? Vec3(delta / norm) : Vec3::Zero();
}

// The angle bearing residual (θ/s)·v, v = B(τ̂)ᵀu, s = ‖v‖ = sin θ, c = τ̂ᵀu = cos θ, u = y/‖y‖,
// y = R_uᵀ(t_v − t_u): the tangent-plane vector of length θ = atan2(s, c), the angle from τ̂ to u.
// To first order it is v (noise.h's bearing error); unlike v it does not vanish again at
// u = −τ̂, where it is largest (π). dr/du = f Bᵀ + v (g vᵀBᵀ + f_c τ̂ᵀ), f = θ/s, g = (∂f/∂s)/s,
// f_c = ∂f/∂c, then du/dy = (I − uuᵀ)/‖y‖; series below s = 1e-6. At y = 0, u = 0, r = 0 and
// the Jacobians are zero.
void AngleBearingResidual(const Vec3& tau_hat, const SE3& x_u, const SE3& x_v, bool jac, EdgeResidual* out) {
  out->dim = 2;
  const Vec3 y = RelativePosition(x_u, x_v, 0, jac, out);
  const double n = y.norm();
  const Eigen::Matrix<double, 3, 2> B = BearingBasis(tau_hat);
  const Vec3 u = Direction(y, n);
  const Eigen::Vector2d v = B.transpose() * u;
  const double s = v.norm(), c = tau_hat.dot(u), q = s * s + c * c;
  const bool series = s < 1e-6 && c > 0;
  const double theta = std::atan2(s, c);
  const double f = n == 0 ? 0 : series ? 1 / c - s * s / (3 * c * c * c) : theta / s;
  out->r.head<2>() = f * v;
  if (!jac) return;
  Eigen::Matrix<double, 2, 3> D = Eigen::Matrix<double, 2, 3>::Zero();
  if (n > 0) {
    const double g = series ? -2 / (3 * c * c * c) : (c * s / q - theta) / (s * s * s);
    const double f_c = series ? -1 / (c * c) : -1 / q;
    const Eigen::Matrix<double, 2, 3> dr_du =
        f * B.transpose() + v * (g * v.transpose() * B.transpose() + f_c * tau_hat.transpose());
    D = dr_du * (Mat3::Identity() - u * u.transpose()) / n;
  }
  const Mat66 Ju = out->J_u, Jv = out->J_v;
  out->J_u.setZero();
  out->J_v.setZero();
  out->J_u.topRows<2>() = D * Ju.topRows<3>();
  out->J_v.topRows<2>() = D * Jv.topRows<3>();
}

// r ← W r, J ← W J, with W padded to 6×6: fixed-size products, no allocation in the inner loop.
void Whiten(const Covariance& W, bool jac, EdgeResidual* out) {
  MRLOC_CHECK(W.cols() == out->dim && W.rows() <= 6, "whitening " << W.rows() << "x" << W.cols() << " for a residual of " << out->dim);
  const int d = out->dim, m = static_cast<int>(W.rows());
  Mat66 W6 = Mat66::Zero();
  W6.topLeftCorner(m, d) = W;
  out->r.tail(6 - d).setZero();  // unused entries: zero, so that they cannot reach W r
  out->r = (W6 * out->r).eval();
  if (jac) {  // rows d..5 of J are zero (EvaluateEdge)
    out->J_u = (W6 * out->J_u).eval();
    out->J_v = (W6 * out->J_v).eval();
  }
  out->dim = m;
}

}  // namespace

int ResidualDim(MeasurementType type) {
  switch (type) {
    case MeasurementType::kPose: return 6;
    case MeasurementType::kDistance: return 1;
    default: return 3;
  }
}

SE3 Retract(const SE3& x, const Vec6& delta) {
  return SE3(x.rotation() * SO3::Exp(delta.tail<3>()), x.translation() + delta.head<3>());
}

void EvaluateEdge(const CostEdge& e, const SE3& x_u_in, const SE3& x_v_in, bool jac,
                  EdgeResidual* out) {
  const SE3& x_u = e.u == kGroundedIndex ? e.fixed : x_u_in;
  const SE3& x_v = e.v == kGroundedIndex ? e.fixed : x_v_in;
  out->dim = ResidualDim(TypeOf(e.z));
  if (jac) {
    out->J_u.setZero();
    out->J_v.setZero();
  }
  std::visit(
      [&](const auto& z) {
        using Z = std::decay_t<decltype(z)>;
        if constexpr (std::is_same_v<Z, PoseMeasurement>) {
          out->r.head<3>() = RelativePosition(x_u, x_v, 0, jac, out) - z.T_ij.translation();
          RotationResidual(z.T_ij.rotation(), x_u.rotation(), x_v.rotation(), 3, jac, out);
        } else if constexpr (std::is_same_v<Z, OrientationMeasurement>) {
          RotationResidual(z.R_ij, x_u.rotation(), x_v.rotation(), 0, jac, out);
        } else if constexpr (std::is_same_v<Z, PositionMeasurement>) {
          out->r.head<3>() = RelativePosition(x_u, x_v, 0, jac, out) - z.t_ij;
        } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {
          if (e.bearing == BearingResidual::kAngle) return AngleBearingResidual(z.tau_ij, x_u, x_v, jac, out);
          const Vec3 delta = x_v.translation() - x_u.translation();
          const double n = delta.norm();
          out->r.head<3>() = RelativePosition(x_u, x_v, 0, jac, out) - z.tau_ij * n;
          if (jac) {
            // d(τ̂‖Δ‖)/dt_v = τ̂ uᵀ.
            const Mat3 D = z.tau_ij * Direction(delta, n).transpose();
            out->J_v.block<3, 3>(0, 0) -= D;
            out->J_u.block<3, 3>(0, 0) += D;
          }
        } else {
          const Vec3 delta = x_v.translation() - x_u.translation();
          const double n = delta.norm();
          out->r[0] = n - z.d_ij;
          if (jac) {
            const Vec3 u = Direction(delta, n);
            out->J_v.block<1, 3>(0, 0) = u.transpose();
            out->J_u.block<1, 3>(0, 0) = -u.transpose();
          }
        }
      },
      e.z);
  if (e.u == kGroundedIndex && jac) out->J_u.setZero();
  if (e.v == kGroundedIndex && jac) out->J_v.setZero();
  if (e.whiten.size() > 0) Whiten(e.whiten, jac, out);
}

double EdgeCost(const CostEdge& e, const SE3& x_u_in, const SE3& x_v_in) {
  if (e.whiten.size() > 0 || e.bearing == BearingResidual::kAngle) {
    EdgeResidual res;
    EvaluateEdge(e, x_u_in, x_v_in, false, &res);
    return 0.5 * res.r.head(res.dim).squaredNorm();
  }
  const SE3& x_u = e.u == kGroundedIndex ? e.fixed : x_u_in;
  const SE3& x_v = e.v == kGroundedIndex ? e.fixed : x_v_in;
  auto rot2 = [&](const SO3& R_hat) {
    const double t = (R_hat.Inverse() * (x_u.rotation().Inverse() * x_v.rotation())).Angle();
    return t * t;
  };
  auto y = [&] { return Vec3(x_u.rotation().matrix().transpose() * (x_v.translation() - x_u.translation())); };
  return 0.5 * std::visit(
                   [&](const auto& z) -> double {
                     using Z = std::decay_t<decltype(z)>;
                     if constexpr (std::is_same_v<Z, PoseMeasurement>) {
                       return (y() - z.T_ij.translation()).squaredNorm() + rot2(z.T_ij.rotation());
                     } else if constexpr (std::is_same_v<Z, OrientationMeasurement>) {
                       return rot2(z.R_ij);
                     } else if constexpr (std::is_same_v<Z, PositionMeasurement>) {
                       return (y() - z.t_ij).squaredNorm();
                     } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {
                       return (y() - z.tau_ij * (x_v.translation() - x_u.translation()).norm()).squaredNorm();
                     } else {
                       const double d = (x_v.translation() - x_u.translation()).norm() - z.d_ij;
                       return d * d;
                     }
                   },
                   e.z);
}

PoseGraphCost::PoseGraphCost(int num_nodes, std::vector<CostEdge> edges)
    : num_nodes_(num_nodes), edges_(std::move(edges)) {
  for (const CostEdge& e : edges_) {
    MRLOC_CHECK(e.v == kGroundedIndex || (e.v >= 0 && e.v < num_nodes_), "edge to " << e.v);
    MRLOC_CHECK(e.u == kGroundedIndex || (e.u >= 0 && e.u < num_nodes_), "edge from " << e.u);
    MRLOC_CHECK(e.u != e.v, "self edge on " << e.v << " (at most one end may be fixed)");
  }
}

double PoseGraphCost::Cost(std::span<const SE3> x) const {
  MRLOC_CHECK(static_cast<int>(x.size()) == num_nodes_, "values size");
  double f = 0;
  for (const CostEdge& e : edges_) f += EdgeCost(e, ValueU(e, x), ValueV(e, x));
  return f;
}

double MeasurementScale(const Measurement& z) {
  return std::visit(
      [](const auto& m) -> double {
        using Z = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<Z, PoseMeasurement>) return m.T_ij.translation().norm();
        else if constexpr (std::is_same_v<Z, PositionMeasurement>) return m.t_ij.norm();
        else if constexpr (std::is_same_v<Z, DistanceMeasurement>) return m.d_ij;
        else return 1.0;
      },
      z);
}

double ResidualScale(const CostEdge& e, const SE3& x_u, const SE3& x_v) {
  // Whitening scales every entry by at most W's largest row sum.
  const double w = e.whiten.size() > 0 ? e.whiten.cwiseAbs().rowwise().sum().maxCoeff() : 1.0;
  return w * (1 + x_u.translation().norm() + x_v.translation().norm() + MeasurementScale(e.z));
}

double PoseGraphCost::CostAndGradient(std::span<const SE3> x, std::vector<Vec6>* grad,
                                      double* rounding, double* grad_rounding) const {
  MRLOC_CHECK(static_cast<int>(x.size()) == num_nodes_, "values size");
  grad->assign(num_nodes_, Vec6::Zero());
  double f = 0;
  double noise = 0, grad_noise = 0;
  EdgeResidual res;
  for (const CostEdge& e : edges_) {
    const SE3& x_u = ValueU(e, x);
    const SE3& x_v = ValueV(e, x);
    EvaluateEdge(e, x_u, x_v, true, &res);
    const auto r = res.r.head(res.dim);
    f += 0.5 * r.squaredNorm();
    if (rounding) noise += r.norm() * ResidualScale(e, x_u, x_v);
    if (grad_rounding)
      grad_noise += (res.J_u.topRows(res.dim).norm() + res.J_v.topRows(res.dim).norm()) * ResidualScale(e, x_u, x_v);
    if (e.v != kGroundedIndex) (*grad)[e.v] += res.J_v.topRows(res.dim).transpose() * r;
    if (e.u != kGroundedIndex) (*grad)[e.u] += res.J_u.topRows(res.dim).transpose() * r;
  }
  if (rounding) *rounding = 16 * std::numeric_limits<double>::epsilon() * (noise + f);
  if (grad_rounding) *grad_rounding = std::numeric_limits<double>::epsilon() * grad_noise;
  return f;
}

double GradientNorm(const std::vector<Vec6>& grad) {
  double s = 0;
  for (const Vec6& g : grad) s += g.squaredNorm();
  return std::sqrt(s);
}

}  // namespace mrloc
