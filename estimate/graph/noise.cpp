#include "estimate/graph/noise.h"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "estimate/common/check.h"

namespace mrloc {

int TangentDim(MeasurementType type) {
  switch (type) {
    case MeasurementType::kPose: return 6;
    case MeasurementType::kOrientation: return 3;
    case MeasurementType::kPosition: return 3;
    case MeasurementType::kBearing: return 2;
    case MeasurementType::kDistance: return 1;
  }
  MRLOC_CHECK(false, "bad MeasurementType " << static_cast<int>(type));
}

Eigen::Matrix<double, 3, 2> BearingBasis(const Vec3& tau) {
  int e = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(tau[i]) < std::abs(tau[e])) e = i;
  const Vec3 b1 = Vec3::Unit(e).cross(tau).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = b1;
  B.col(1) = tau.cross(b1);
  return B;
}

std::optional<Covariance> ProjectPoseCovariance(const PoseMeasurement& z, const Mat6& cov, MeasurementType to) {
  const Mat3 R = z.T_ij.rotation().matrix();
  const Vec3 t = z.T_ij.translation();
  Mat3 S_t = R * cov.topLeftCorner<3, 3>() * R.transpose();  // of t in t + δ
  S_t = 0.5 * (S_t + S_t.transpose()).eval();  // exactly symmetric, as a file holds it
  switch (to) {
    case MeasurementType::kPose: return Covariance(cov);
    case MeasurementType::kOrientation: return Covariance(cov.bottomRightCorner<3, 3>());
    case MeasurementType::kPosition: return Covariance(S_t);
    case MeasurementType::kBearing: {
      const double n = t.norm();
      if (!(n > 0)) return std::nullopt;
      const Eigen::Matrix<double, 3, 2> B = BearingBasis(t / n);
      const Eigen::Matrix2d S = B.transpose() * S_t * B / (n * n);
      return Covariance(0.5 * (S + S.transpose()));
    }
    case MeasurementType::kDistance: {
      const double n = t.norm();
      Covariance c(1, 1);
      c(0, 0) = n > 0 ? (t / n).dot(S_t * (t / n)) : S_t.trace() / 3;  // at 0: the mean over directions
      return c;
    }
  }
  MRLOC_CHECK(false, "bad MeasurementType " << static_cast<int>(to));
}

std::string CovarianceProblem(const Covariance& cov, int dim) {
  std::ostringstream why;
  if (cov.rows() != dim || cov.cols() != dim) {
    why << "covariance is " << cov.rows() << "x" << cov.cols() << ", not " << dim << "x" << dim;
    return why.str();
  }
  if (!cov.allFinite()) return "covariance has a NaN or infinite entry";
  for (Eigen::Index i = 0; i < cov.size(); ++i)
    if (std::fpclassify(cov.data()[i]) == FP_SUBNORMAL) return "covariance has a subnormal entry (below 2.2e-308)";
  const double scale = cov.cwiseAbs().maxCoeff();
  if ((cov - cov.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return "covariance is not symmetric";
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
      Eigen::MatrixXd(cov), Eigen::EigenvaluesOnly).eigenvalues();  // ascending
  if (!(lambda(0) > 0)) return "covariance is not positive definite";
  if (!(lambda(0) >= kMinCovarianceEigenvalue)) {
    why << "covariance has an eigenvalue " << lambda(0) << " below " << kMinCovarianceEigenvalue
        << " (a standard deviation under 1e-12)";
    return why.str();
  }
  if (!(lambda(lambda.size() - 1) <= kMaxCovarianceCondition * lambda(0))) {
    why << "covariance is numerically singular: condition number " << lambda(lambda.size() - 1) / lambda(0)
        << " above " << kMaxCovarianceCondition;
    return why.str();
  }
  return "";
}

std::vector<double> UpperTriangle(const Covariance& cov) {
  std::vector<double> cells;
  for (int r = 0; r < cov.rows(); ++r)
    for (int c = r; c < cov.cols(); ++c) cells.push_back(cov(r, c));
  return cells;
}

Covariance FromUpperTriangle(const std::vector<double>& cells, int dim) {
  MRLOC_CHECK(static_cast<int>(cells.size()) == TriangleCells(dim), cells.size() << " cells for " << dim << "x" << dim);
  Covariance cov(dim, dim);
  std::size_t i = 0;
  for (int r = 0; r < dim; ++r)
    for (int c = r; c < dim; ++c) cov(r, c) = cov(c, r) = cells[i++];
  return cov;
}

Mat6 ComposeCovariance(const Mat6& P_a, const SE3& T_ab, const Mat6& P_ab) {
  const Mat6 A = T_ab.Inverse().Adjoint();
  const Mat6 P = A * P_a * A.transpose() + P_ab;
  return 0.5 * (P + P.transpose());
}

Covariance SqrtInformation(const Covariance& cov) {
  // cov = L Lᵀ (Cholesky) ⇒ cov⁻¹ = L⁻ᵀ L⁻¹ ⇒ the square root is L⁻¹.
  Eigen::LLT<Eigen::MatrixXd> llt{Eigen::MatrixXd(cov)};
  MRLOC_CHECK(llt.info() == Eigen::Success, "covariance not positive definite");
  const Eigen::MatrixXd L = llt.matrixL();
  return Covariance(L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(cov.rows(), cov.cols())));
}

}  // namespace mrloc
