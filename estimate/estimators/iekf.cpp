#include "estimate/estimators/iekf.h"

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/graph.h"

namespace mrloc {

namespace {

// diag(R, I): e = A·ξ for a pose with rotation R (δt = Rρ, δθ = φ).
Mat6 ErrorFromTangent(const Mat3& R) {
  Mat6 A = Mat6::Identity();
  A.topLeftCorner<3, 3>() = R;
  return A;
}

// The whitened cost edge of one measurement between (robot_u, 0) and (robot_v, 0), or from
// (robot_u, 0) to a landmark: variable 0 is robot_u, variable 1 robot_v (graph.h, BuildCost).
CostEdge WhitenedEdge(int robot_u, int robot_v, const Measurement& z, EdgeKind kind, int landmark, const Vec3& p_0l,
                      const Covariance& cov) {
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  g.AddNode({robot_u, 0});
  const PoseId to = kind == EdgeKind::kLandmark ? kGroundedNode : PoseId{robot_v, 0};
  if (kind != EdgeKind::kLandmark) g.AddNode(to);
  g.AddEdge({{robot_u, 0}, to, z, kind, landmark, p_0l, cov});
  CostOptions o;
  o.weighting = Weighting::kCovariance;
  return BuildCost(g, o).cost.edges()[0];
}

}  // namespace

void IekfOptions::Validate() const {
  ValidateLandmarkGate(landmark_gate, "iekf");
  if (!(known_prior_sigma > 0)) throw UsageError("iekf: known_prior_sigma must be > 0");
}

Iekf::Iekf(IekfOptions options) : options_(std::move(options)) { options_.Validate(); }

void Iekf::Reset(const Priors& priors) {
  index_.clear();
  x_.clear();
  for (const auto& [robot, T] : priors.T_0i) {
    index_[robot] = static_cast<int>(x_.size());
    x_.push_back(QuatPose::FromSE3(T));
  }
  P_ = Eigen::MatrixXd::Zero(6 * static_cast<long>(x_.size()), 6 * static_cast<long>(x_.size()));
  for (const auto& [robot, T] : priors.T_0i) {
    const auto it = priors.cov.find(robot);
    const Mat6 S = it != priors.cov.end()
                       ? it->second
                       : Mat6(Mat6::Identity() * (options_.known_prior_sigma * options_.known_prior_sigma));
    const Mat6 A = ErrorFromTangent(T.rotation().matrix());
    P_.block<6, 6>(Block(robot), Block(robot)) = A * S * A.transpose();
  }
}

void Iekf::Predict(const StepInput& in) {
  const long n = P_.rows();
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n), GQG = Eigen::MatrixXd::Zero(n, n);
  for (const auto& [robot, row] : OdometryRowsOf(in, index_)) {
    const int b = Block(robot);
    const SE3& U = row->T_prev_curr;
    QuatPose& x = X(robot);
    const Mat3 R_prev = x.q.toRotationMatrix();
    x = Compose(x, U);
    const Mat3 R_new = x.q.toRotationMatrix();
    Mat6 F = Mat6::Identity();
    F.block<3, 3>(0, 3) = -R_prev * SO3::Hat(U.translation());
    F.block<3, 3>(3, 3) = U.rotation().matrix().transpose();
    const Mat6 G = ErrorFromTangent(R_new);
    Phi.block<6, 6>(b, b) = F;
    MRLOC_CHECK(row->cov.rows() == 6, "inter-time covariance " << row->cov.rows() << "x" << row->cov.cols());
    GQG.block<6, 6>(b, b) = G * Mat6(row->cov) * G.transpose();
  }
  P_ = Phi * P_ * Phi.transpose() + GQG;
}

void Iekf::Update(const CostEdge& e, int robot_u, int robot_v) {
  EdgeResidual res;
  const SE3 T_u = X(robot_u).ToSE3();
  const SE3 T_v = robot_v > 0 ? X(robot_v).ToSE3() : SE3::Identity();
  EvaluateEdge(e, T_u, T_v, true, &res);
  const int m = res.dim;
  const long n = P_.rows();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n);
  H.middleCols(Block(robot_u), 6) = res.J_u.topRows(m);
  if (robot_v > 0) H.middleCols(Block(robot_v), 6) = res.J_v.topRows(m);
  const Eigen::MatrixXd S = H * P_ * H.transpose() + Eigen::MatrixXd::Identity(m, m);
  const Eigen::MatrixXd K = S.ldlt().solve(H * P_).transpose();  // P Hᵀ S⁻¹ (P, S symmetric)
  const Eigen::VectorXd delta = -K * res.r.head(m);
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(n, n) - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * K.transpose();
  // Injection and reset, every robot (the correlations correct them all).
  Eigen::MatrixXd Gr = Eigen::MatrixXd::Identity(n, n);
  for (std::size_t b = 0; b < x_.size(); ++b) {
    const Vec6 d = delta.segment<6>(6 * static_cast<long>(b));
    const Vec3 half = 0.5 * d.tail<3>();
    x_[b].t += d.head<3>();
    x_[b].q = (x_[b].q * Eigen::Quaterniond(1, half.x(), half.y(), half.z())).normalized();
    Gr.block<3, 3>(6 * static_cast<long>(b) + 3, 6 * static_cast<long>(b) + 3) = Mat3::Identity() - SO3::Hat(half);
  }
  P_ = Gr * P_ * Gr.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

StepOutput Iekf::Step(const StepInput& in) {
  RequireCovariances(in, "iekf");
  if (in.k > 0) Predict(in);
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(index_.count(r.observer) && index_.count(r.target), "unknown robot in a row of step " << in.k);
    Update(WhitenedEdge(r.observer, r.target, r.z, EdgeKind::kInterRobot, 0, Vec3::Zero(), r.cov), r.observer,
           r.target);
  }
  StepOutput out;
  std::map<int, SE3> predicted;
  for (const auto& [robot, b] : index_) predicted[robot] = x_[b].ToSE3();
  std::vector<LandmarkRow> kept;
  out.landmarks_gated = GateLandmarks(
      in.rows.landmark, [&](int robot) -> const SE3& { return predicted.at(robot); }, options_.landmark_gate, &kept);
  for (const LandmarkRow& r : kept) {
    MRLOC_CHECK(index_.count(r.observer), "unknown robot " << r.observer);
    Update(WhitenedEdge(r.observer, 0, r.z, EdgeKind::kLandmark, r.landmark, r.p_0l, r.cov), r.observer, 0);
  }
  for (const auto& [robot, b] : index_) {
    out.T_0i[robot] = x_[b].ToSE3();
    const Mat6 A_inv = ErrorFromTangent(out.T_0i[robot].rotation().matrix().transpose());
    out.cov[robot] = A_inv * P_.block<6, 6>(6 * b, 6 * b) * A_inv.transpose();
  }
  return out;
}

}  // namespace mrloc
