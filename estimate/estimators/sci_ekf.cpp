#include "estimate/estimators/sci_ekf.h"

#include <set>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/noise.h"

namespace mrloc {

void SciEkfOptions::Validate() const {
  CiEkfOptions c;
  c.landmark_gate = landmark_gate;
  c.known_prior_sigma = known_prior_sigma;
  c.omega_tolerance = omega_tolerance;
  c.Validate("sci-ekf");
}

long NumbersIn(const SciEkfMessage&) { return 6 + 21 + 21; }  // the pose, D and I

SplitBelief SciPairUpdateAt(int u, const SplitBelief& belief_u, int v, const SplitBelief& belief_v,
                            std::span<const FilterRow> rows, double omega) {
  MRLOC_CHECK(omega > 0 && omega <= 1, "ω = " << omega);
  if (omega == 1) return belief_u;
  JointPoseFilter f;
  f.Reset({{{u, belief_u.T}, {v, belief_v.T}},
           {{u, belief_u.D / omega + belief_u.I}, {v, belief_v.D / (1 - omega) + belief_v.I}}},
          1);
  Eigen::MatrixXd independent = f.ErrorStateCovariance({{u, belief_u.I}});  // v's share is dependent
  f.Update(rows, &independent);
  StepOutput out;
  f.Report(&out);
  const Mat6 I = f.XiCovarianceOf(u, independent);
  return {out.T_0i.at(u), out.cov.at(u) - I, I};
}

SplitBelief SciPairUpdate(int u, const SplitBelief& belief_u, int v, const SplitBelief& belief_v,
                          std::span<const FilterRow> rows, const SciEkfOptions& options, double* omega) {
  const double w = ChooseOmega([&](double x) { return SciPairUpdateAt(u, belief_u, v, belief_v, rows, x).P(); },
                               belief_u.P(), options.omega_objective, options.omega_tolerance);
  if (omega) *omega = w;
  return SciPairUpdateAt(u, belief_u, v, belief_v, rows, w);  // ω = 1: the prior
}

SciEkf::SciEkf(SciEkfOptions options) : options_(std::move(options)) { options_.Validate(); }

void SciEkf::Reset(const Priors& priors) {
  belief_.clear();
  for (const auto& [robot, T] : priors.T_0i)
    belief_[robot] = {T, Mat6::Zero(), InitialCovariance(priors.cov, robot, options_.known_prior_sigma)};
  channel_ = {};
  next_k_ = 0;
}

StepOutput SciEkf::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == next_k_, "step " << in.k << " out of order");
  ++next_k_;
  RequireCovariances(in, "sci-ekf", "its noise model (a filter)");
  StepOutput out;
  // 1. Prediction: both parts transported, the odometry noise independent.
  if (in.k > 0)
    for (const auto& [robot, row] : OdometryRowsOf(in, belief_)) {
      SplitBelief& b = belief_.at(robot);
      b.D = ComposeCovariance(b.D, row->T_prev_curr, Mat6::Zero());
      b.I = ComposeCovariance(b.I, row->T_prev_curr, Mat6(row->cov));
      b.T = b.T * row->T_prev_curr;
    }
  // 2. Own landmark sightings, one row at a time.
  std::map<int, std::vector<LandmarkRow>> seen;
  for (const LandmarkRow& r : in.rows.landmark) seen[r.observer].push_back(r);
  for (const auto& [robot, rows] : seen) {
    SplitBelief& b = belief_.at(robot);
    Mat6 P = b.P();
    out.landmarks_gated += UpdateOwnLandmarks(robot, rows, options_.landmark_gate, &b.T, &P, &b.I);
    b.D = P - b.I;
  }
  // 3. Exchange: observers send their belief, the robots measured reply with theirs.
  std::map<int, std::set<int>> measured;  // observer → the robots it measured
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(belief_.count(r.observer) && belief_.count(r.target), "unknown robot in a row of step " << in.k);
    measured[r.observer].insert(r.target);
  }
  for (const auto& [from, targets] : measured)
    for (int to : targets) channel_.Send(SciEkfMessage{from, to, in.k, belief_.at(from)});
  std::map<int, std::map<int, SplitBelief>> heard;  // robot → sender → its belief
  std::set<int> shared;                              // robots whose belief an observer fuses
  for (const auto& [robot, b] : belief_)
    for (const SciEkfMessage& m : channel_.Receive(robot)) {
      shared.insert(robot);
      if (!measured[robot].count(m.from)) channel_.Send(SciEkfMessage{robot, m.from, in.k, b});
      heard[robot][m.from] = m.belief;
    }
  for (const auto& [robot, b] : belief_)
    for (const SciEkfMessage& m : channel_.Receive(robot)) heard[robot][m.from] = m.belief;
  MRLOC_CHECK(channel_.Empty(), "undelivered messages");
  // 4. Each observer fuses its own rows about each robot it measured.
  std::map<int, SplitBelief> updated = belief_;
  for (const auto& [robot, targets] : measured) {
    SplitBelief& mine = updated.at(robot);
    for (int j : targets) {
      std::vector<FilterRow> rows;
      for (const InterRobotRow& r : in.rows.inter_robot)
        if (r.observer == robot && r.target == j) rows.push_back(MakeFilterRow(robot, j, r.z, false, 0, Vec3::Zero(), r.cov));
      mine = SciPairUpdate(robot, mine, j, heard.at(robot).at(j), rows, options_);
    }
  }
  // 5. A belief another robot fused is no longer independent of the others.
  for (int robot : shared) {
    SplitBelief& b = updated.at(robot);
    b.D += b.I;
    b.I.setZero();
  }
  belief_ = std::move(updated);
  for (const auto& [robot, b] : belief_) {
    out.T_0i[robot] = b.T;
    out.cov[robot] = b.P();
  }
  out.sent = channel_.TakeStats();
  return out;
}

}  // namespace mrloc
