#include "estimate/estimators/joint_filter.h"

#include "estimate/common/check.h"
#include "estimate/common/chi_square.h"
#include "estimate/common/error.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/graph.h"

namespace mrloc {

void JointFilterOptions::Validate(const char* who) const {
  ValidateLandmarkGate(landmark_gate, who);
  ValidateChi2Gate(chi2_gate, who);
  if (!(known_prior_sigma > 0)) throw UsageError(std::string(who) + ": known_prior_sigma must be > 0");
}

std::vector<FilterRow> JointPoseFilter::InterRobotRows(const StepInput& in) const {
  std::vector<FilterRow> rows;
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(Has(r.observer) && Has(r.target), "unknown robot in a row of step " << in.k);
    rows.push_back(MakeFilterRow(r.observer, r.target, r.z, false, 0, Vec3::Zero(), r.cov));
    rows.back().id = RejectedRowOf(r);
  }
  return rows;
}

std::vector<FilterRow> JointPoseFilter::LandmarkRows(const StepInput& in, double gate, long* gated) const {
  std::map<int, SE3> predicted;
  for (const LandmarkRow& r : in.rows.landmark) {
    MRLOC_CHECK(Has(r.observer), "unknown robot " << r.observer);
    predicted[r.observer] = Pose(r.observer);
  }
  std::vector<LandmarkRow> kept;
  *gated = GateLandmarks(in.rows.landmark, [&](int robot) -> const SE3& { return predicted.at(robot); }, gate, &kept);
  std::vector<FilterRow> rows;
  for (const LandmarkRow& r : kept) {
    rows.push_back(MakeFilterRow(r.observer, 0, r.z, true, r.landmark, r.p_0l, r.cov));
    rows.back().id = {true, r.source_line, r.k, r.observer, r.landmark, TypeOf(r.z)};
  }
  return rows;
}

FilterRow MakeFilterRow(int robot_u, int robot_v, const Measurement& z, bool landmark, int landmark_id,
                        const Vec3& p_0l, const Covariance& cov) {
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  g.AddNode({robot_u, 0});
  const PoseId to = landmark ? kGroundedNode : PoseId{robot_v, 0};
  if (!landmark) g.AddNode(to);
  g.AddEdge({{robot_u, 0}, to, z, landmark ? EdgeKind::kLandmark : EdgeKind::kInterRobot, landmark_id, p_0l, cov});
  CostOptions o;
  o.weighting = Weighting::kCovariance;
  return {BuildCost(g, o).cost.edges()[0], robot_u, landmark ? 0 : robot_v};
}

void JointPoseFilter::Reset(const Priors& priors, double known_prior_sigma) {
  index_.clear();
  x_.clear();
  for (const auto& [robot, T] : priors.T_0i) {
    index_[robot] = static_cast<int>(x_.size());
    x_.push_back(QuatPose::FromSE3(T));
  }
  P_ = Eigen::MatrixXd::Zero(6 * static_cast<long>(x_.size()), 6 * static_cast<long>(x_.size()));
  for (const auto& [robot, T] : priors.T_0i) {
    const Mat6 S = InitialCovariance(priors.cov, robot, known_prior_sigma);
    const Mat6 A = RotationBlockDiag(T.rotation().matrix());
    P_.block<6, 6>(Block(robot), Block(robot)) = A * S * A.transpose();
  }
}

void JointPoseFilter::Predict(const StepInput& in) {
  const long n = P_.rows();
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n), GQG = Eigen::MatrixXd::Zero(n, n);
  for (const auto& [robot, row] : OdometryRowsOf(in, index_)) {
    const int b = Block(robot);
    const SE3& U = row->T_prev_curr;
    QuatPose& x = x_[static_cast<std::size_t>(index_.at(robot))];
    const Mat3 R_prev = x.q.toRotationMatrix();
    x = Compose(x, U);
    const Mat3 R_new = x.q.toRotationMatrix();
    Mat6 F = Mat6::Identity();
    F.block<3, 3>(0, 3) = -R_prev * SO3::Hat(U.translation());
    F.block<3, 3>(3, 3) = U.rotation().matrix().transpose();
    const Mat6 G = RotationBlockDiag(R_new);
    Phi.block<6, 6>(b, b) = F;
    MRLOC_CHECK(row->cov.rows() == 6, "inter-time covariance " << row->cov.rows() << "x" << row->cov.cols());
    GQG.block<6, 6>(b, b) = G * Mat6(row->cov) * G.transpose();
  }
  P_ = Phi * P_ * Phi.transpose() + GQG;
}

void JointPoseFilter::Linearize(std::span<const FilterRow> rows, Eigen::MatrixXd* H, Eigen::VectorXd* r) const {
  long m = 0;
  std::vector<EdgeResidual> res(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const FilterRow& row = rows[i];
    MRLOC_CHECK(Has(row.robot_u) && (row.robot_v == 0 || Has(row.robot_v)), "a row of an unknown robot");
    EvaluateEdge(row.edge, Pose(row.robot_u), row.robot_v > 0 ? Pose(row.robot_v) : SE3::Identity(), true, &res[i]);
    m += res[i].dim;
  }
  *H = Eigen::MatrixXd::Zero(m, P_.rows());
  r->resize(m);
  long at = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int d = res[i].dim;
    H->block(at, Block(rows[i].robot_u), d, 6) = res[i].J_u.topRows(d);
    if (rows[i].robot_v > 0) H->block(at, Block(rows[i].robot_v), d, 6) += res[i].J_v.topRows(d);
    r->segment(at, d) = res[i].r.head(d);
    at += d;
  }
}

Mat3 AttitudeResetJacobian(const Vec3& delta_theta) {
  const Vec3 a = 0.5 * delta_theta;
  return (Mat3::Identity() - SO3::Hat(a)) / (1 + a.squaredNorm());
}

void JointPoseFilter::Update(std::span<const FilterRow> rows, Eigen::MatrixXd* part) {
  Eigen::MatrixXd H;
  Eigen::VectorXd r;
  Linearize(rows, &H, &r);
  const long m = H.rows();
  if (m == 0) return;
  const long n = P_.rows();
  MRLOC_CHECK(!part || (part->rows() == n && part->cols() == n), "a covariance part of the wrong size");
  Eigen::VectorXd delta;
  if (m <= n || part) {
    const Eigen::MatrixXd S = H * P_ * H.transpose() + Eigen::MatrixXd::Identity(m, m);
    const Eigen::MatrixXd K = S.ldlt().solve(H * P_).transpose();  // P Hᵀ S⁻¹ (P, S symmetric)
    delta = -K * r;
    const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n, n) - K * H;
    P_ = IKH * P_ * IKH.transpose() + K * K.transpose();
    if (part) *part = IKH * *part * IKH.transpose() + K * K.transpose();
  } else {
    // More rows than states: the information form, the same update in exact arithmetic
    // (P⁺ = (P⁻¹ + HᵀH)⁻¹, δ = −P⁺Hᵀr) at O(n³ + mn²) instead of O(m³).
    const Eigen::LDLT<Eigen::MatrixXd> Pinv(P_);
    Eigen::MatrixXd Info = Pinv.solve(Eigen::MatrixXd::Identity(n, n));
    Info = 0.5 * (Info + Info.transpose()).eval();
    Info += H.transpose() * H;
    const Eigen::LDLT<Eigen::MatrixXd> L(Info);
    delta = -L.solve(H.transpose() * r);
    P_ = L.solve(Eigen::MatrixXd::Identity(n, n));
  }
  // Injection and reset, every robot (the correlations correct them all).
  Eigen::MatrixXd Gr = Eigen::MatrixXd::Identity(n, n);
  for (std::size_t b = 0; b < x_.size(); ++b) {
    const Vec6 d = delta.segment<6>(6 * static_cast<long>(b));
    const Vec3 half = 0.5 * d.tail<3>();
    x_[b].t += d.head<3>();
    x_[b].q = (x_[b].q * Eigen::Quaterniond(1, half.x(), half.y(), half.z())).normalized();
    Gr.block<3, 3>(6 * static_cast<long>(b) + 3, 6 * static_cast<long>(b) + 3) = AttitudeResetJacobian(d.tail<3>());
  }
  P_ = Gr * P_ * Gr.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  if (part) {
    *part = Gr * *part * Gr.transpose();
    *part = 0.5 * (*part + part->transpose()).eval();
  }
}

Eigen::MatrixXd JointPoseFilter::ErrorStateCovariance(const std::map<int, Mat6>& cov) const {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(P_.rows(), P_.cols());
  for (const auto& [robot, S] : cov) {
    const Mat6 A = RotationBlockDiag(Pose(robot).rotation().matrix());
    M.block<6, 6>(Block(robot), Block(robot)) = A * S * A.transpose();
  }
  return M;
}

Mat6 JointPoseFilter::XiCovarianceOf(int robot, const Eigen::MatrixXd& M) const {
  const Mat6 A_inv = RotationBlockDiag(Pose(robot).rotation().matrix().transpose());
  return A_inv * M.block<6, 6>(Block(robot), Block(robot)) * A_inv.transpose();
}

Eigen::MatrixXd JointPoseFilter::XiCovariance() const {
  Eigen::MatrixXd S(P_.rows(), P_.cols());
  for (const auto& [a, ia] : index_)
    for (const auto& [b, ib] : index_)
      S.block<6, 6>(6 * ia, 6 * ib) = RotationBlockDiag(Pose(a).rotation().matrix().transpose()) *
                                      P_.block<6, 6>(6 * ia, 6 * ib) *
                                      RotationBlockDiag(Pose(b).rotation().matrix());
  return S;
}

void JointPoseFilter::SetXiCovariance(const Eigen::MatrixXd& S) {
  MRLOC_CHECK(S.rows() == P_.rows() && S.cols() == P_.cols(), "a joint covariance of the wrong size");
  for (const auto& [a, ia] : index_)
    for (const auto& [b, ib] : index_)
      P_.block<6, 6>(6 * ia, 6 * ib) = RotationBlockDiag(Pose(a).rotation().matrix()) *
                                       S.block<6, 6>(6 * ia, 6 * ib) *
                                       RotationBlockDiag(Pose(b).rotation().matrix().transpose());
}

bool JointPoseFilter::InnovationPasses(const FilterRow& row, double p) const {
  if (p <= 0) return true;
  Eigen::MatrixXd H;
  Eigen::VectorXd r;
  Linearize(std::span(&row, 1), &H, &r);
  const long d = H.rows();
  const Eigen::MatrixXd S = H * P_ * H.transpose() + Eigen::MatrixXd::Identity(d, d);  // whitened: R = I
  return ChiSquarePasses(r.dot(S.ldlt().solve(r)), static_cast<double>(d), p);
}

void JointPoseFilter::Report(StepOutput* out) const {
  for (const auto& [robot, b] : index_) {
    out->T_0i[robot] = x_[static_cast<std::size_t>(b)].ToSE3();
    out->cov[robot] = XiCovarianceOf(robot, P_);
  }
}

long UpdateOwnLandmarks(int robot, std::span<const LandmarkRow> rows, double gate, SE3* T, Mat6* P, Mat6* part) {
  std::vector<LandmarkRow> kept;
  const long gated = GateLandmarks(rows, [&](int) -> const SE3& { return *T; }, gate, &kept);
  JointPoseFilter f;
  f.Reset({{{robot, *T}}, {{robot, *P}}}, 1);
  Eigen::MatrixXd share = part ? f.ErrorStateCovariance({{robot, *part}}) : Eigen::MatrixXd();
  for (const LandmarkRow& r : kept) {
    const FilterRow row = MakeFilterRow(robot, 0, r.z, true, r.landmark, r.p_0l, r.cov);
    f.Update(std::span(&row, 1), part ? &share : nullptr);
  }
  StepOutput o;
  f.Report(&o);
  *T = o.T_0i.at(robot);
  *P = o.cov.at(robot);
  if (part) *part = f.XiCovarianceOf(robot, share);
  return gated;
}

}  // namespace mrloc
