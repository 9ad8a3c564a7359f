#include "datasets/odometry/diff_drive.h"

#include <algorithm>
#include <cmath>

#include "datasets/io/csv.h"
#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

std::vector<OdometrySample> ReadStream(const std::filesystem::path& path, std::vector<std::string_view> header) {
  CsvReader r(path, header);
  std::vector<OdometrySample> out;
  while (r.Next()) {
    OdometrySample s{r.Double(0), r.Double(1), header.size() > 2 ? r.Double(2) : 0.0, r.line()};
    if (!std::isfinite(s.t) || !std::isfinite(s.a) || !std::isfinite(s.b))
      throw InputError(path, r.line(), "values must be finite");
    if (!out.empty() && !(s.t > out.back().t))
      throw InputError(path, r.line(), "time " + FormatDouble(s.t) + " does not increase (previous " +
                                           FormatDouble(out.back().t) + " at line " + std::to_string(out.back().line) + ")");
    out.push_back(s);
  }
  return out;
}

// Arc-length factors: sin(a)/a and (1 - cos a)/a, with their derivatives, stable near 0.
void ArcFactors(double a, double* s, double* c, double* ds, double* dc) {
  if (std::abs(a) < 1e-4) {
    const double a2 = a * a;
    *s = 1 - a2 / 6;
    *c = a / 2 - a * a2 / 24;
    *ds = -a / 3;
    *dc = 0.5 - a2 / 8;
    return;
  }
  *s = std::sin(a) / a;
  *c = (1 - std::cos(a)) / a;
  *ds = (a * std::cos(a) - std::sin(a)) / (a * a);
  *dc = (a * std::sin(a) - (1 - std::cos(a))) / (a * a);
}

}  // namespace

void WheelOdometryParams::Validate() const {
  if (!(wheel_radius > 0)) throw UsageError("odometry wheel_radius must be > 0");
  if (!(track_width > 0)) throw UsageError("odometry track_width must be > 0");
  if (!(ticks_per_rev > 0)) throw UsageError("odometry ticks_per_rev must be > 0");
  if (!(k_wheel >= 0) || !(k_yaw >= 0) || !(k_yaw_per_m >= 0) || !(k_turn >= 0)) throw UsageError("odometry noise gains must be >= 0");
  if (!(max_gap > 0)) throw UsageError("odometry max_gap must be > 0");
}

SE3 PlanarIncrement::ToSE3() const { return SE3(SO3::FromAxisAngle(Vec3::UnitZ(), theta), Vec3(x, y, 0)); }

Mat6 PlanarIncrement::TangentCovariance(double out_of_plane_var) const {
  // T·Exp(ξ) with T = (Rz(θ), p): δp = R ρ, δθ = φz, so ρ = Rᵀ δp.
  Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
  const double c = std::cos(theta), s = std::sin(theta);
  J(0, 0) = c; J(0, 1) = s; J(1, 0) = -s; J(1, 1) = c;
  const Eigen::Matrix3d P = J * cov * J.transpose();
  Mat6 S = Mat6::Zero();
  const int idx[3] = {0, 1, 5};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) S(idx[r], idx[k]) = P(r, k);
  S(2, 2) = S(3, 3) = S(4, 4) = out_of_plane_var;
  return S;
}

std::vector<OdometrySample> ReadOdometry(const std::filesystem::path& path, OdometryKind kind) {
  return kind == OdometryKind::kTicks ? ReadStream(path, {"t", "left_ticks", "right_ticks"})
                                      : ReadStream(path, {"t", "v", "omega"});
}

std::vector<OdometrySample> ReadGyro(const std::filesystem::path& path) { return ReadStream(path, {"t", "omega_z"}); }

void ComposeArc(PlanarIncrement* inc, double ds, double dth, const Eigen::Matrix2d& U) {
  double fs, fc, dfs, dfc;
  ArcFactors(dth, &fs, &fc, &dfs, &dfc);
  const double lx = ds * fs, ly = ds * fc;  // the arc's own displacement, in its start frame
  const double c = std::cos(inc->theta), s = std::sin(inc->theta);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -s * lx - c * ly;
  F(1, 2) = c * lx - s * ly;
  Eigen::Matrix<double, 3, 2> G;
  // d(lx, ly)/d(ds, dθ)
  const double dlx_dds = fs, dly_dds = fc, dlx_dth = ds * dfs, dly_dth = ds * dfc;
  G(0, 0) = c * dlx_dds - s * dly_dds;
  G(1, 0) = s * dlx_dds + c * dly_dds;
  G(0, 1) = c * dlx_dth - s * dly_dth;
  G(1, 1) = s * dlx_dth + c * dly_dth;
  G(2, 0) = 0;
  G(2, 1) = 1;
  inc->cov = F * inc->cov * F.transpose() + G * U * G.transpose();
  inc->x += c * lx - s * ly;
  inc->y += s * lx + c * ly;
  inc->theta += dth;
}

void FuseYaw(PlanarIncrement* inc, double z, double var) {
  const double S = inc->cov(2, 2) + var;
  if (!(S > 0)) return;
  const Eigen::Vector3d K = inc->cov.col(2) / S;
  const double innov = z - inc->theta;
  inc->x += K(0) * innov;
  inc->y += K(1) * innov;
  inc->theta += K(2) * innov;
  const Eigen::RowVector3d h(0, 0, 1);
  inc->cov = (Eigen::Matrix3d::Identity() - K * h) * inc->cov;
  inc->cov = 0.5 * (inc->cov + inc->cov.transpose()).eval();
}

void FuseIncrement(PlanarIncrement* inc, const Eigen::Vector3d& z, const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d S = inc->cov + R;
  const Eigen::Matrix3d K = inc->cov * S.inverse();
  Eigen::Vector3d innov(z(0) - inc->x, z(1) - inc->y, std::remainder(z(2) - inc->theta, 2 * M_PI));
  const Eigen::Vector3d dx = K * innov;
  inc->x += dx(0);
  inc->y += dx(1);
  inc->theta += dx(2);
  inc->cov = (Eigen::Matrix3d::Identity() - K) * inc->cov;
  inc->cov = 0.5 * (inc->cov + inc->cov.transpose()).eval();
}

std::vector<VisualOdometryRow> ReadVisualOdometry(const std::filesystem::path& path) {
  CsvReader r(path, {"t0", "t1", "x", "y", "theta", "var_x", "var_y", "var_theta"});
  std::vector<VisualOdometryRow> out;
  while (r.Next()) {
    VisualOdometryRow v;
    v.t0 = r.Double(0);
    v.t1 = r.Double(1);
    v.z = Eigen::Vector3d(r.Double(2), r.Double(3), r.Double(4));
    v.var = Eigen::Vector3d(r.Double(5), r.Double(6), r.Double(7));
    v.line = r.line();
    if (!(v.t1 > v.t0)) throw InputError(path, r.line(), "t1 must be after t0");
    if (!(v.var.minCoeff() > 0)) throw InputError(path, r.line(), "variances must be positive");
    if (!out.empty() && v.t0 < out.back().t0) throw InputError(path, r.line(), "t0 goes backwards");
    out.push_back(v);
  }
  return out;
}

double IntegrateGyro(const std::vector<OdometrySample>& g, double ta, double tb) {
  double sum = 0;
  for (size_t i = 0; i < g.size(); ++i) {
    const double s0 = std::max(ta, g[i].t);
    const double s1 = std::min(tb, i + 1 < g.size() ? g[i + 1].t : tb);
    if (s1 > s0) sum += g[i].a * (s1 - s0);
  }
  return sum;
}

OdometryIntegrator::OdometryIntegrator(OdometryKind kind, WheelOdometryParams params, std::vector<OdometrySample> s)
    : kind_(kind), p_(params), s_(std::move(s)) {
  p_.Validate();
  MRLOC_CHECK(s_.size() >= 2, "an odometry stream needs at least two samples");
}

double OdometryIntegrator::t_begin() const { return s_.front().t; }
double OdometryIntegrator::t_end() const { return s_.back().t; }

std::vector<std::pair<double, double>> OdometryIntegrator::Gaps() const {
  std::vector<std::pair<double, double>> g;
  for (size_t i = 1; i < s_.size(); ++i)
    if (s_[i].t - s_[i - 1].t > p_.max_gap) g.emplace_back(s_[i - 1].t, s_[i].t - s_[i - 1].t);
  return g;
}

PlanarIncrement OdometryIntegrator::Between(double ta, double tb) const {
  MRLOC_CHECK(Covers(ta, tb), "odometry does not cover [" << ta << ", " << tb << "]");
  PlanarIncrement inc;
  // Index of the sample interval [s_i, s_{i+1}] holding time t.
  auto interval = [&](double t) {
    auto it = std::upper_bound(s_.begin(), s_.end(), t, [](double v, const OdometrySample& x) { return v < x.t; });
    return static_cast<size_t>(std::max<long>(0, std::min<long>(static_cast<long>(s_.size()) - 2, (it - s_.begin()) - 1)));
  };
  const double m_per_tick = 2 * M_PI * p_.wheel_radius / p_.ticks_per_rev;
  const double q = 2.0 * m_per_tick * m_per_tick / 12.0;  // two readings' quantisation, per wheel
  auto ticks_at = [&](double t, double* l, double* r) {
    const size_t i = interval(t);
    const double f = (t - s_[i].t) / (s_[i + 1].t - s_[i].t);
    *l = s_[i].a + f * (s_[i + 1].a - s_[i].a);
    *r = s_[i].b + f * (s_[i + 1].b - s_[i].b);
  };
  const size_t i0 = interval(ta), i1 = interval(tb);
  double t_prev = ta;
  double l_prev = 0, r_prev = 0;
  if (kind_ == OdometryKind::kTicks) ticks_at(ta, &l_prev, &r_prev);
  double ql = 0, qr = 0;  // quantisation is per reading: counted once over the whole interval
  for (size_t i = i0; i <= i1; ++i) {
    const double t_next = std::min(tb, s_[i + 1].t);
    if (t_next <= t_prev) continue;
    double ds = 0, dth = 0;
    Eigen::Matrix2d U = Eigen::Matrix2d::Zero();  // of (ds, dθ)
    if (kind_ == OdometryKind::kTicks) {
      double l, r;
      ticks_at(t_next, &l, &r);
      const double dl = (l - l_prev) * m_per_tick, dr = (r - r_prev) * m_per_tick;
      ds = 0.5 * (dl + dr);
      dth = (dr - dl) / p_.track_width;
      // (ds, dθ) = M (dl, dr)
      Eigen::Matrix2d M;
      M << 0.5, 0.5, -1 / p_.track_width, 1 / p_.track_width;
      const Eigen::Matrix2d W = Eigen::Vector2d(p_.k_wheel * std::abs(dl), p_.k_wheel * std::abs(dr)).asDiagonal();
      U = M * W * M.transpose();
      l_prev = l;
      r_prev = r;
    } else {
      const double dt = t_next - t_prev;
      ds = s_[i].a * dt;
      dth = s_[i].b * dt;
      U(0, 0) = p_.k_wheel * std::abs(ds);
      U(1, 1) = p_.k_yaw * std::abs(dth) + p_.k_yaw_per_m * std::abs(ds);
    }
    ComposeArc(&inc, ds, dth, U);
    inc.cov.topLeftCorner<2, 2>().diagonal().array() += p_.k_turn * std::abs(dth);
    t_prev = t_next;
  }
  if (kind_ == OdometryKind::kTicks && tb > ta) {
    // Quantisation of the interval's end readings: independent per wheel, on (ds, dθ).
    Eigen::Matrix2d M;
    M << 0.5, 0.5, -1 / p_.track_width, 1 / p_.track_width;
    ql = qr = q;
    const Eigen::Matrix2d Uq = M * Eigen::Vector2d(ql, qr).asDiagonal() * M.transpose();
    // Applied as a final zero-length arc's noise (its displacement Jacobian at the end heading).
    ComposeArc(&inc, 0.0, 0.0, Uq);
  }
  return inc;
}

}  // namespace mrloc
