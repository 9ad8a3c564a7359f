#include "estimate/estimators/cc_ekf.h"

#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/ci_ekf.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/noise.h"

namespace mrloc {

void CcEkfOptions::Validate() const {
  CiEkfOptions c;
  c.landmark_gate = landmark_gate;
  c.known_prior_sigma = known_prior_sigma;
  c.Validate("cc-ekf");
  ValidateChi2Gate(chi2_gate, "cc-ekf");
}

long NumbersIn(const CcEkfMessage& m) {
  long n = 6 + 21 + 36;  // the pose, its covariance and the cross factor
  for (const InterRobotRow& r : m.measurements) n += NumbersIn(r.z) + TriangleCells(static_cast<int>(r.cov.rows()));
  return n;
}

Mat6 AdmissibleCrossCovariance(const Mat6& P_a, const Mat6& P_b, const Mat6& C) {
  const Eigen::LLT<Mat6> La(P_a), Lb(P_b);
  MRLOC_CHECK(La.info() == Eigen::Success && Lb.info() == Eigen::Success, "a covariance not positive definite");
  // W = L_a⁻¹ C L_b⁻ᵀ: the joint matrix is ⪰ 0 iff ‖W‖₂ ≤ 1.
  const Mat6 W = Lb.matrixL().solve(La.matrixL().solve(C).transpose()).transpose();
  const double s = Eigen::JacobiSVD<Mat6>(W).singularValues()(0);
  return s > kMaxCrossCorrelation ? Mat6(C * (kMaxCrossCorrelation / s)) : C;
}

CcEkf::CcEkf(CcEkfOptions options) : options_(std::move(options)) { options_.Validate(); }

void CcEkf::Reset(const Priors& priors) {
  agent_.clear();
  for (const auto& [robot, T] : priors.T_0i) {
    Agent& a = agent_[robot];
    a.T = T;
    a.P = InitialCovariance(priors.cov, robot, options_.known_prior_sigma);
    for (const auto& [other, T_other] : priors.T_0i)
      if (other != robot) a.sigma[other] = Mat6::Zero();
  }
  channel_ = {};
  next_k_ = 0;
}

void CcEkf::CarryFactors(Agent* a, const Mat6& P_before, int except) {
  const Eigen::LDLT<Mat6> L(P_before);
  for (auto& [l, s] : a->sigma)
    if (l != except) s = a->P * L.solve(s);
}

void CcEkf::ExchangeAndUpdate(int a, int b, const std::vector<InterRobotRow>& ab, const std::vector<InterRobotRow>& ba,
                              int k, std::vector<RejectedRow>* rejected) {
  // a → b: the request.
  const Agent& A = agent_.at(a);
  channel_.Send(CcEkfMessage{a, b, k, A.T, A.P, A.sigma.at(b), ab});
  std::vector<CcEkfMessage> got = channel_.Receive(b);
  MRLOC_CHECK(got.size() == 1, "robot " << b << " received " << got.size() << " requests");
  const CcEkfMessage& req = got.front();
  // b: the joint update of the pair, from the exact joint prior.
  Agent& B = agent_.at(b);
  JointPoseFilter f;
  f.Reset({{{a, req.T}, {b, B.T}}, {{a, req.P}, {b, B.P}}}, 1);
  Eigen::MatrixXd S = f.XiCovariance();
  const int ia = a < b ? 0 : 6, ib = a < b ? 6 : 0;  // blocks in robot id order
  S.block<6, 6>(ia, ib) = AdmissibleCrossCovariance(req.P, B.P, req.sigma * B.sigma.at(a).transpose());
  S.block<6, 6>(ib, ia) = S.block<6, 6>(ia, ib).transpose();
  f.SetXiCovariance(S);
  std::vector<FilterRow> rows;  // each gated on its own innovation at the joint prior, as the ekf's
  auto add = [&](const InterRobotRow& r) {
    FilterRow row = MakeFilterRow(r.observer, r.target, r.z, false, 0, Vec3::Zero(), r.cov);
    row.id = RejectedRowOf(r);
    if (f.InnovationPasses(row, options_.chi2_gate)) rows.push_back(std::move(row));
    else rejected->push_back(row.id);
  };
  for (const InterRobotRow& r : req.measurements) add(r);
  for (const InterRobotRow& r : ba) add(r);
  f.Update(rows);
  const Eigen::MatrixXd post = f.XiCovariance();
  const Mat6 P_b = B.P;
  B.T = f.Pose(b);
  B.P = post.block<6, 6>(ib, ib);
  B.sigma.at(a) = Mat6::Identity();
  CarryFactors(&B, P_b, a);
  // b → a: the reply.
  channel_.Send(CcEkfMessage{b, a, k, f.Pose(a), post.block<6, 6>(ia, ia), post.block<6, 6>(ia, ib), {}});
  got = channel_.Receive(a);
  MRLOC_CHECK(got.size() == 1, "robot " << a << " received " << got.size() << " replies");
  Agent& mine = agent_.at(a);
  const Mat6 P_a = mine.P;
  mine.T = got.front().T;
  mine.P = got.front().P;
  mine.sigma.at(b) = got.front().sigma;
  CarryFactors(&mine, P_a, b);
}

StepOutput CcEkf::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == next_k_, "step " << in.k << " out of order");
  ++next_k_;
  RequireCovariances(in, "cc-ekf", "its noise model (a filter)");
  StepOutput out;
  // 1. Prediction, each robot with its own odometry; its factors move with its F.
  if (in.k > 0)
    for (const auto& [robot, row] : OdometryRowsOf(in, agent_)) {
      Agent& a = agent_.at(robot);
      const Mat6 F = row->T_prev_curr.Inverse().Adjoint();
      a.P = ComposeCovariance(a.P, row->T_prev_curr, Mat6(row->cov));
      a.T = a.T * row->T_prev_curr;
      for (auto& [l, s] : a.sigma) s = F * s;
    }
  // 2. Own landmark sightings.
  std::map<int, std::vector<LandmarkRow>> seen;
  for (const LandmarkRow& r : in.rows.landmark) seen[r.observer].push_back(r);
  for (const auto& [robot, rows] : seen) {
    Agent& a = agent_.at(robot);
    const Mat6 P = a.P;
    out.landmarks_gated += UpdateOwnLandmarks(robot, rows, options_.landmark_gate, &a.T, &a.P);
    CarryFactors(&a, P, 0);
  }
  // 3–4. The measuring pairs in order, each with its rows in both directions.
  std::map<std::pair<int, int>, std::pair<std::vector<InterRobotRow>, std::vector<InterRobotRow>>> pairs;
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(agent_.count(r.observer) && agent_.count(r.target), "unknown robot in a row of step " << in.k);
    MRLOC_CHECK(r.observer != r.target, "robot " << r.observer << " measuring itself at step " << in.k);
    auto& p = pairs[{std::min(r.observer, r.target), std::max(r.observer, r.target)}];
    (r.observer < r.target ? p.first : p.second).push_back(r);
  }
  for (const auto& [pair, rows] : pairs)
    ExchangeAndUpdate(pair.first, pair.second, rows.first, rows.second, in.k, &out.rejected);
  std::sort(out.rejected.begin(), out.rejected.end());
  MRLOC_CHECK(channel_.Empty(), "undelivered messages");
  for (const auto& [robot, a] : agent_) {
    out.T_0i[robot] = a.T;
    out.cov[robot] = a.P;
  }
  out.sent = channel_.TakeStats();
  return out;
}

}  // namespace mrloc
