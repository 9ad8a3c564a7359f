#include "estimate/estimators/drpgo.h"

#include <algorithm>
#include <tuple>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/noise.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"

namespace mrloc {

long NumbersIn(const DrpgoMessage& m) {
  long n = 6;  // the pose estimate: 3 for position, 3 for orientation
  if (m.P_from) n += 21;
  if (m.chain) n += 6 + 21;
  for (const InterRobotRow& r : m.measurements) {
    n += NumbersIn(r.z);
    if (m.row_covariances) n += TriangleCells(static_cast<int>(r.cov.rows()));
  }
  return n;
}

void DrpgoOptions::Validate(const char* who) const {
  LocalGraphOptions::Validate(who);
  ValidatePcm(pcm, pcm_exact_max, who);
}

DrpgoAgent::DrpgoAgent(int robot, const SE3& T_0i_initial, const DrpgoOptions& options, const Mat6& P_initial,
                       std::optional<EpgoSolverOptions> euclidean, bool retain_covariance)
    : robot_(robot), T_0i_(T_0i_initial), options_(options), cov_{P_initial}, euclidean_(euclidean),
      retain_(retain_covariance) {
  if (options_.pcm > 0) pcm_.emplace(options_.pcm, options_.pcm_exact_max);
}

DrpgoMessage DrpgoAgent::MessageTo(int to) {
  DrpgoMessage m{robot_, to, k_, T_0i_, {}, std::nullopt, std::nullopt, false};
  if (SendsCovariance()) m.P_from = cov_.P;
  m.row_covariances = SendsCovariance() || pcm_.has_value();
  if (pcm_) {
    const auto last = last_sent_k_.find(to);
    if (last != last_sent_k_.end() && last->second < k_) {
      OdometryChain c{last->second, SE3::Identity(), Mat6::Zero()};
      for (int k = last->second + 1; k <= k_; ++k) {
        const auto& [U, Q] = odometry_[static_cast<std::size_t>(k - 1)];
        c.P = ComposeCovariance(c.P, U, Q);
        c.O = c.O * U;
      }
      m.chain = c;
    }
    last_sent_k_[to] = k_;
  }
  return m;
}

void DrpgoAgent::Predict(int k, const InterTimeRow* odometry) {
  MRLOC_CHECK(k == k_ + 1, "agent " << robot_ << ": step " << k << " after " << k_);
  MRLOC_CHECK((k == 0) == (odometry == nullptr), "inter-time measurement iff k > 0");
  k_ = k;
  if (odometry) {
    T_0i_ = T_0i_ * odometry->T_prev_curr;
    cov_.Propagate(*odometry, options_, retain_ ? "drpgo-cov" : nullptr);
    if (pcm_) {
      pcm_->AddOdometryRow(robot_, k, *odometry);  // checks the covariance
      odometry_.emplace_back(odometry->T_prev_curr, Mat6(odometry->cov));
    }
  }
  neighbour_prior_.clear();
  neighbour_cov_.clear();
  local_edges_.clear();
  landmarks_.clear();
  sent_to_.clear();
}

long DrpgoAgent::SeeLandmarks(std::span<const LandmarkRow> own, double gate) {
  for (const LandmarkRow& r : own)
    MRLOC_CHECK(r.observer == robot_ && r.k == k_, "row not robot " << robot_ << "'s at " << k_);
  return GateLandmarks(own, [&](int) -> const SE3& { return T_0i_; }, gate, &landmarks_);
}

void DrpgoAgent::SendMeasurements(std::span<const InterRobotRow> own,
                                  SimulatedChannel<DrpgoMessage>* ch) {
  std::map<int, DrpgoMessage> out;
  for (const InterRobotRow& r : own) {
    MRLOC_CHECK(r.observer == robot_ && r.k == k_, "row not robot " << robot_ << "'s at " << k_);
    auto it = out.find(r.target);
    if (it == out.end()) it = out.emplace(r.target, MessageTo(r.target)).first;
    it->second.measurements.push_back(r);
    local_edges_.push_back(r);
  }
  for (auto& [to, m] : out) {
    sent_to_.push_back(to);
    ch->Send(std::move(m));
  }
}

void DrpgoAgent::Absorb(const DrpgoMessage& m) {
  MRLOC_CHECK(m.to == robot_ && m.k == k_, "misrouted message");
  neighbour_prior_[m.from] = m.T_0_from;
  if (m.P_from) neighbour_cov_[m.from] = *m.P_from;
  if (pcm_ && m.chain) pcm_->AddOdometry(m.from, m.chain->from_k, m.k, m.chain->O, m.chain->P);
  for (const InterRobotRow& r : m.measurements) {
    MRLOC_CHECK(r.observer == m.from && r.target == robot_, "message carries another pair's row");
    local_edges_.push_back(r);
  }
}

void DrpgoAgent::ReceiveAndReply(SimulatedChannel<DrpgoMessage>* ch) {
  for (const DrpgoMessage& m : ch->Receive(robot_)) {
    Absorb(m);
    if (std::find(sent_to_.begin(), sent_to_.end(), m.from) == sent_to_.end()) {
      sent_to_.push_back(m.from);
      ch->Send(MessageTo(m.from));
    }
  }
}

void DrpgoAgent::ReceiveReplies(SimulatedChannel<DrpgoMessage>* ch) {
  for (const DrpgoMessage& m : ch->Receive(robot_)) Absorb(m);
  // Assumption 2: every robot i measured has answered.
  for (int j : sent_to_) {
    MRLOC_CHECK(neighbour_prior_.count(j), "robot " << j << " did not answer robot " << robot_);
  }
}

std::vector<int> DrpgoAgent::Neighbours() const {
  std::vector<int> n;
  for (const auto& [j, T] : neighbour_prior_) n.push_back(j);
  return n;
}

std::optional<SolveSummary> DrpgoAgent::Solve() {
  rejected_.clear();
  if (pcm_) {  // the pose rows of step k outside their pair's maximum consistent set are left out
    // In one order for both robots of a pair, so that they find the same clique.
    std::vector<InterRobotRow> rows = local_edges_;
    std::sort(rows.begin(), rows.end(), [](const InterRobotRow& a, const InterRobotRow& b) {
      return std::tie(a.observer, a.target, a.source_line) < std::tie(b.observer, b.target, b.source_line);
    });
    pcm_->AddRows(k_, rows);
    std::vector<InterRobotRow> kept;
    for (const InterRobotRow& r : local_edges_) {
      if (std::holds_alternative<PoseMeasurement>(r.z) && pcm_->Outliers().count(r.source_line))
        rejected_.push_back(RejectedRowOf(r));
      else kept.push_back(r);
    }
    local_edges_.swap(kept);
  }
  const LocalGraph g{robot_, T_0i_, neighbour_prior_, local_edges_, landmarks_, cov_.P, neighbour_cov_, k_};
  if (!HasMeasurements(g)) return std::nullopt;
  const SE3 T_prior = T_0i_;
  std::optional<Mat6> bound;
  const SolveSummary s = SolveLocalGraph(g, options_, &T_0i_, euclidean_ ? &*euclidean_ : nullptr, &rejected_,
                                         retain_ ? &bound : nullptr);
  if (!retain_) return s;
  // drpgo-cov: where the bound on the solution is wider than the prior (the trace, weighted
  // only), the prior is kept, as ci-ekf keeps it when no ω helps; the CI bound would otherwise
  // compound step after step where the rows constrain little (distances). It is kept too where
  // no bound holds (a collapsed bearing, local_graph.h BearingCollapsed).
  if (!bound || (options_.Weighted() && bound->trace() > cov_.P.trace())) {
    T_0i_ = T_prior;
  } else {
    cov_.P = *bound;
  }
  return s;
}

Drpgo::Drpgo(DrpgoOptions options) : options_(options) { options_.Validate(); }

Drpgo::Drpgo(DrpgoOptions options, const char* who, bool retain_covariance)
    : options_(options), who_(who), retain_(retain_covariance) {
  options_.Validate(who);
}

Drpgo::Drpgo(DrpgoOptions options, const EpgoSolverOptions& euclidean, const char* who)
    : options_(options), euclidean_(euclidean), who_(who) {
  options_.Validate(who);
  euclidean.Validate(who);
}

void Drpgo::Reset(const Priors& priors) {
  agents_.clear();
  for (const auto& [robot, T] : priors.T_0i)
    agents_.emplace(robot, DrpgoAgent(robot, T, options_, PriorCovariance::Initial(priors, robot, options_), euclidean_,
                                      retain_));
  channel_ = {};
  next_k_ = 0;
}

StepOutput Drpgo::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == next_k_, "step " << in.k << " out of order");
  ++next_k_;
  if (options_.NeedsCovariance() || retain_)
    RequireCovariances(in, who_, retain_ ? "drpgo-cov" : options_.CovarianceReason());
  // 1. Priors T̂_0j(k).
  const auto odometry = OdometryRowsOf(in, agents_);
  for (auto& [robot, agent] : agents_) agent.Predict(in.k, in.k > 0 ? odometry.at(robot) : nullptr);
  // 2. Exchange: own measurements, then replies.
  std::map<int, std::vector<InterRobotRow>> own;
  for (const InterRobotRow& r : in.rows.inter_robot) own[r.observer].push_back(r);
  std::map<int, std::vector<LandmarkRow>> seen;
  for (const LandmarkRow& r : in.rows.landmark) seen[r.observer].push_back(r);
  StepOutput out;
  for (auto& [robot, agent] : agents_) out.landmarks_gated += agent.SeeLandmarks(seen[robot], options_.landmark_gate);
  for (auto& [robot, agent] : agents_) agent.SendMeasurements(own[robot], &channel_);
  for (auto& [robot, agent] : agents_) agent.ReceiveAndReply(&channel_);
  for (auto& [robot, agent] : agents_) agent.ReceiveReplies(&channel_);
  MRLOC_CHECK(channel_.Empty(), "undelivered messages");
  // 3–4. Local solves (synchronous: every prior was formed before any solve).
  std::map<RejectedRow, int> rejected_by;
  for (auto& [robot, agent] : agents_) {
    if (auto s = agent.Solve()) out.solves.push_back(*s);
    out.T_0i[robot] = agent.estimate();
    if (retain_) out.cov[robot] = agent.covariance();
    for (const RejectedRow& r : agent.rejected()) ++rejected_by[r];
  }
  // An inter-robot row is in the local graphs of both its robots: it counts as rejected only when
  // both left it out, since otherwise it still moves an estimate. A landmark row is its observer's.
  for (const auto& [row, count] : rejected_by)
    if (row.landmark || count == 2) out.rejected.push_back(row);
  out.sent = channel_.TakeStats();
  return out;
}

}  // namespace mrloc
