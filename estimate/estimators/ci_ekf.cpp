#include "estimate/estimators/ci_ekf.h"

#include <algorithm>
#include <cmath>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/noise.h"

namespace mrloc {

void CiEkfOptions::Validate(const char* who) const {
  ValidateLandmarkGate(landmark_gate, who);
  if (!(known_prior_sigma > 0)) throw UsageError(std::string(who) + ": known_prior_sigma must be > 0");
  if (!(omega_tolerance > 0 && omega_tolerance < 0.5))
    throw UsageError(std::string(who) + ": omega_tolerance must be in (0, 0.5)");
}

long NumbersIn(const CiEkfMessage& m) {
  long n = 6 + 21;  // the pose and its covariance
  for (const InterRobotRow& r : m.measurements) n += NumbersIn(r.z) + TriangleCells(static_cast<int>(r.cov.rows()));
  return n;
}

namespace {

// The joint EKF update of joint_filter.h from the prior diag(S_u, S_v); robot u's block.
PoseBelief JointUpdate(int u, const SE3& T_u, const Mat6& S_u, int v, const SE3& T_v, const Mat6& S_v,
                       std::span<const FilterRow> rows) {
  JointPoseFilter f;
  f.Reset({{{u, T_u}, {v, T_v}}, {{u, S_u}, {v, S_v}}}, 1);
  f.Update(rows);
  StepOutput out;
  f.Report(&out);
  return {out.T_0i.at(u), out.cov.at(u)};
}

}  // namespace

namespace {

double Objective(const Mat6& P, CiObjective o) { return o == CiObjective::kTrace ? P.trace() : std::log(P.determinant()); }

}  // namespace

double ChooseOmega(const std::function<Mat6(double)>& posterior, const Mat6& prior, CiObjective o, double tolerance) {
  auto f = [&](double w) { return Objective(posterior(w), o); };
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = tolerance / 2, b = 1 - tolerance / 2;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tolerance) {
    if (fc < fd) {
      b = d, d = c, fd = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + g * (b - a);
      fd = f(d);
    }
  }
  return std::min(fc, fd) < Objective(prior, o) ? (fc < fd ? c : d) : 1.0;
}

PoseBelief CiPairUpdateAt(int u, const PoseBelief& belief_u, int v, const PoseBelief& belief_v,
                          std::span<const FilterRow> rows, double omega) {
  MRLOC_CHECK(omega > 0 && omega <= 1, "ω = " << omega);
  if (omega == 1) return belief_u;
  return JointUpdate(u, belief_u.T, belief_u.P / omega, v, belief_v.T, belief_v.P / (1 - omega), rows);
}

PoseBelief CiPairUpdate(int u, const PoseBelief& belief_u, int v, const PoseBelief& belief_v,
                        std::span<const FilterRow> rows, const CiEkfOptions& options, double* omega) {
  if (options.fusion == CiFusion::kNaive) {
    if (omega) *omega = 0;
    return JointUpdate(u, belief_u.T, belief_u.P, v, belief_v.T, belief_v.P, rows);
  }
  const double w = ChooseOmega([&](double x) { return CiPairUpdateAt(u, belief_u, v, belief_v, rows, x).P; },
                               belief_u.P, options.omega_objective, options.omega_tolerance);
  if (omega) *omega = w;
  return CiPairUpdateAt(u, belief_u, v, belief_v, rows, w);  // ω = 1: the prior
}

CiEkf::CiEkf(CiEkfOptions options) : options_(std::move(options)) { options_.Validate(); }

void CiEkf::Reset(const Priors& priors) {
  belief_.clear();
  for (const auto& [robot, T] : priors.T_0i)
    belief_[robot] = {T, InitialCovariance(priors.cov, robot, options_.known_prior_sigma)};
  channel_ = {};
  next_k_ = 0;
}

StepOutput CiEkf::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == next_k_, "step " << in.k << " out of order");
  ++next_k_;
  RequireCovariances(in, "ci-ekf", "its noise model (a filter)");
  StepOutput out;
  // 1. Prediction, each robot with its own odometry.
  if (in.k > 0)
    for (const auto& [robot, row] : OdometryRowsOf(in, belief_)) {
      PoseBelief& b = belief_.at(robot);
      b.P = ComposeCovariance(b.P, row->T_prev_curr, Mat6(row->cov));
      b.T = b.T * row->T_prev_curr;
    }
  // 2. Own landmark sightings: the EKF update of one robot's state, one row at a time.
  std::map<int, std::vector<LandmarkRow>> seen;
  for (const LandmarkRow& r : in.rows.landmark) seen[r.observer].push_back(r);
  for (const auto& [robot, rows] : seen) {
    PoseBelief& b = belief_.at(robot);
    out.landmarks_gated += UpdateOwnLandmarks(robot, rows, options_.landmark_gate, &b.T, &b.P);
  }
  // 3. Exchange: observers send their rows with their belief, the robots measured reply.
  std::map<int, std::map<int, CiEkfMessage>> outbox;  // from → to → message
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(belief_.count(r.observer) && belief_.count(r.target), "unknown robot in a row of step " << in.k);
    auto& m = outbox[r.observer][r.target];
    m.from = r.observer, m.to = r.target, m.k = in.k, m.belief = belief_.at(r.observer);
    m.measurements.push_back(r);
  }
  for (auto& [from, to_m] : outbox)
    for (auto& [to, m] : to_m) channel_.Send(std::move(m));
  std::map<int, std::map<int, CiEkfMessage>> inbox;  // robot → neighbour → its message
  for (const auto& [robot, b] : belief_)
    for (CiEkfMessage& m : channel_.Receive(robot)) {
      if (!outbox[robot].count(m.from)) channel_.Send(CiEkfMessage{robot, m.from, in.k, b, {}});
      inbox[robot][m.from] = std::move(m);
    }
  for (const auto& [robot, b] : belief_)
    for (CiEkfMessage& m : channel_.Receive(robot)) inbox[robot][m.from] = std::move(m);
  MRLOC_CHECK(channel_.Empty(), "undelivered messages");
  // 4. Each robot fuses with each neighbour in turn: the rows of the pair, either direction.
  std::map<int, PoseBelief> updated = belief_;
  for (auto& [robot, neighbours] : inbox) {
    PoseBelief& mine = updated.at(robot);
    for (const auto& [j, m] : neighbours) {
      std::vector<FilterRow> rows;  // its own rows about j, then j's about it (from the message)
      for (const InterRobotRow& r : in.rows.inter_robot)
        if (r.observer == robot && r.target == j) rows.push_back(MakeFilterRow(robot, j, r.z, false, 0, Vec3::Zero(), r.cov));
      for (const InterRobotRow& r : m.measurements) rows.push_back(MakeFilterRow(j, robot, r.z, false, 0, Vec3::Zero(), r.cov));
      MRLOC_CHECK(!rows.empty(), "robot " << robot << " messaged by " << j << " without a row between them");
      mine = CiPairUpdate(robot, mine, j, m.belief, rows, options_);
    }
  }
  belief_ = std::move(updated);
  for (const auto& [robot, b] : belief_) {
    out.T_0i[robot] = b.T;
    out.cov[robot] = b.P;
  }
  out.sent = channel_.TakeStats();
  return out;
}

}  // namespace mrloc
