#include "estimate/estimators/dmap.h"

#include <cmath>
#include <set>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/distributed/gauss_jordan.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"

namespace mrloc {

long NumbersIn(const DmapDataMessage& m) {
  long n = m.pose ? 6 : 0;
  for (const InterRobotRow& r : m.measurements) n += NumbersIn(r.z) + TriangleCells(static_cast<int>(r.cov.rows()));
  return n;
}

namespace {

// r = x ⊟ x_lin = [t − t_lin; Log(R_linᵀR)] and J = ∂r/∂δ for x ⊕ δ (cost.h): diag(I, Jr⁻¹).
Vec6 BoxMinus(const SE3& x, const SE3& x_lin, Mat6* J) {
  Mat3 J_rot;
  Vec6 r;
  r.head<3>() = x.translation() - x_lin.translation();
  r.tail<3>() = x.rotation().Minus(x_lin.rotation(), &J_rot);
  J->setIdentity();
  J->bottomRightCorner<3, 3>() = J_rot;
  return r;
}

constexpr long kBlock = 36;  // entries of a 6×6 block

}  // namespace

void DmapOptions::Validate(const char* who) const {
  const std::string w = who;
  if (window < 0 || window == 1) throw UsageError(w + ": window must be 0 (every step) or >= 2");
  if (window > 0 && (marginalize_every < 1 || marginalize_every >= window))
    throw UsageError(w + ": marginalize_every must be in 1..window-1");
  if (solve_every < 1) throw UsageError(w + ": solve_every must be >= 1");
  if (cg_iterations < -1) throw UsageError(w + ": cg_iterations must be -1 (the team size), 0 (to convergence) or > 0");
  if (!(cg_tolerance >= 0) || !(cg_tolerance < 1)) throw UsageError(w + ": cg_tolerance must be in [0, 1)");
  if (!(initial_lambda > 0) || !std::isfinite(initial_lambda)) throw UsageError(w + ": initial_lambda must be > 0");
  if (!(relative_decrease >= 0) || !(relative_decrease < 1)) throw UsageError(w + ": relative_decrease must be in [0, 1)");
  if (max_iterations < 1) throw UsageError(w + ": max_iterations must be >= 1");
  if (!(known_prior_sigma > 0)) throw UsageError(w + ": known_prior_sigma must be > 0");
  ValidateLandmarkGate(landmark_gate, who);
}

DmapWindow::DmapWindow(const DmapOptions& options, const Priors& priors) : options_(options), priors_(priors), team_([&] {
  std::vector<int> ids;
  for (const auto& [robot, T] : priors.T_0i) ids.push_back(robot);
  return ids;
}()) {}

const SE3& DmapWindow::Pose(int robot, int k) const {
  MRLOC_CHECK(k >= first_ && k <= last_step(), "step " << k << " not in the window " << first_ << ".." << last_step());
  return x_[static_cast<std::size_t>(k - first_)][static_cast<std::size_t>(team_.Rank(robot))];
}

void DmapWindow::SetPose(int robot, int k, const SE3& T) {
  MRLOC_CHECK(k >= first_ && k <= last_step(), "step " << k << " not in the window " << first_ << ".." << last_step());
  x_[static_cast<std::size_t>(k - first_)][static_cast<std::size_t>(team_.Rank(robot))] = T;
}

std::vector<SE3> DmapWindow::Values() const {
  std::vector<SE3> x;
  x.reserve(static_cast<std::size_t>(N() * steps()));
  for (const auto& step : x_) x.insert(x.end(), step.begin(), step.end());
  return x;
}

void DmapWindow::SetValues(const std::vector<SE3>& x) {
  std::size_t v = 0;
  for (auto& step : x_)
    for (SE3& T : step) T = x[v++];
}

long DmapWindow::AddStep(const StepInput& in) {
  MRLOC_CHECK(in.k == (x_.empty() ? 0 : last_step() + 1), "step " << in.k << " out of order");
  const std::vector<int>& ids = team_.robots();
  std::vector<SE3> poses(ids.size());
  if (in.k == 0) {
    for (std::size_t r = 0; r < ids.size(); ++r) poses[r] = priors_.T_0i.at(ids[r]);
  } else {
    const auto odometry = OdometryRowsOf(in, priors_.T_0i);
    for (std::size_t r = 0; r < ids.size(); ++r) poses[r] = x_.back()[r] * odometry.at(ids[r])->T_prev_curr;
  }
  x_.push_back(std::move(poses));
  StoredStep stored;
  stored.inter_time.assign(in.rows.inter_time.begin(), in.rows.inter_time.end());
  const long gated = GateLandmarks(
      in.rows.landmark, [&](int robot) -> const SE3& { return x_.back()[static_cast<std::size_t>(team_.Rank(robot))]; },
      options_.landmark_gate, &stored.landmark);
  // Sec. V-A: each observer sends its measurements to their target; every robot that takes part
  // in a measurement broadcasts its new pose. A target stores what it receives.
  std::map<std::pair<int, int>, std::vector<InterRobotRow>> by_pair;
  std::set<int> involved;
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(priors_.T_0i.count(r.observer) && priors_.T_0i.count(r.target), "unknown robot in a row of step " << in.k);
    by_pair[{r.observer, r.target}].push_back(r);
    involved.insert(r.observer);
    involved.insert(r.target);
  }
  for (auto& [pair, rows] : by_pair) data_.Send({pair.first, pair.second, std::move(rows), std::nullopt});
  for (int robot : involved) data_.Broadcast({robot, 0, {}, x_.back()[static_cast<std::size_t>(team_.Rank(robot))]}, ids);
  for (int robot : ids) {
    for (DmapDataMessage& msg : data_.Receive(robot)) {
      if (msg.pose) {
        MRLOC_CHECK(msg.pose->translation() == Pose(msg.from, in.k).translation(), "a pose broadcast out of step");
      }
      for (InterRobotRow& r : msg.measurements) stored.inter_robot.push_back(std::move(r));
    }
  }
  rows_.push_back(std::move(stored));
  return gated;
}

PoseGraphCost DmapWindow::WindowCost() const {
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  for (int s = 0; s < steps(); ++s)
    for (int robot : team_.robots()) g.AddNode({robot, first_ + s});
  if (!prior_) {
    MRLOC_CHECK(first_ == 0, "no marginal prior after marginalizing");
    for (int robot : team_.robots()) {
      const auto cov = priors_.cov.find(robot);
      g.AddEdge({kGroundedNode, {robot, 0}, PoseMeasurement{priors_.T_0i.at(robot)}, EdgeKind::kPrior, 0, Vec3::Zero(),
                 cov == priors_.cov.end() ? Covariance() : Covariance(cov->second)});
    }
  }
  for (int s = 0; s < steps(); ++s) {
    const int k = first_ + s;
    const StoredStep& rows = rows_[static_cast<std::size_t>(s)];
    if (s > 0) {
      for (const InterTimeRow& r : rows.inter_time)
        g.AddEdge({{r.robot, k - 1}, {r.robot, k}, PoseMeasurement{r.T_prev_curr}, EdgeKind::kInterTime, 0, Vec3::Zero(), r.cov});
    }
    for (const InterRobotRow& r : rows.inter_robot)
      g.AddEdge({{r.observer, k}, {r.target, k}, r.z, EdgeKind::kInterRobot, 0, Vec3::Zero(), r.cov});
    for (const LandmarkRow& r : rows.landmark)
      g.AddEdge({{r.observer, k}, kGroundedNode, r.z, EdgeKind::kLandmark, r.landmark, r.p_0l, r.cov});
  }
  CostOptions o;
  o.weighting = Weighting::kCovariance;
  o.bearing = BearingResidual::kAngle;
  o.known_prior_sigma = options_.known_prior_sigma;
  GraphCost gc = BuildCost(g, o);
  for (std::size_t u = 1; u < gc.variable.size(); ++u) MRLOC_CHECK(gc.variable[u] == static_cast<int>(u) - 1, "variable order");
  return std::move(gc.cost);
}

DmapWindow::Linearized DmapWindow::Linearize(const PoseGraphCost& cost, const std::vector<SE3>& x, bool jacobians,
                                             const std::function<bool(const CostEdge&)>& keep) {
  const int n_robots = N();
  Linearized L;
  L.cost.assign(static_cast<std::size_t>(n_robots), 0);
  std::vector<std::vector<Eigen::Triplet<double>>> trip(static_cast<std::size_t>(n_robots));
  std::vector<Eigen::VectorXd> e(static_cast<std::size_t>(n_robots), Eigen::VectorXd::Zero(6 * steps()));
  std::vector<long> ops(static_cast<std::size_t>(n_robots), 0);
  auto add_block = [&](int a, int b, const Mat6& B) {  // rows of variable a (its owner), columns of b
    const std::size_t r = static_cast<std::size_t>(a % n_robots);
    const int local = 6 * (a / n_robots);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) trip[r].emplace_back(local + i, 6 * b + j, B(i, j));
  };
  EdgeResidual res;
  for (const CostEdge& edge : cost.edges()) {
    if (!keep(edge)) continue;
    EvaluateEdge(edge, ValueU(edge, x), ValueV(edge, x), jacobians, &res);
    const int d = res.dim;
    const auto rr = res.r.head(d);
    L.cost[static_cast<std::size_t>((edge.u != kGroundedIndex ? edge.u : edge.v) % n_robots)] += 0.5 * rr.squaredNorm();
    if (!jacobians) continue;
    const Eigen::Matrix<double, Eigen::Dynamic, 6, 0, 6, 6> Ju = res.J_u.topRows(d), Jv = res.J_v.topRows(d);
    for (int end = 0; end < 2; ++end) {
      const int a = end == 0 ? edge.u : edge.v, b = end == 0 ? edge.v : edge.u;
      if (a == kGroundedIndex) continue;
      const auto& Ja = end == 0 ? Ju : Jv;
      const auto& Jb = end == 0 ? Jv : Ju;
      const std::size_t r = static_cast<std::size_t>(a % n_robots);
      e[r].segment<6>(6 * (a / n_robots)) -= Ja.transpose() * rr;
      add_block(a, a, Ja.transpose() * Ja);
      ops[r] += 2 * kBlock * d + 12L * d;
      if (b != kGroundedIndex) {
        add_block(a, b, Ja.transpose() * Jb);
        ops[r] += 2 * kBlock * d;
      }
    }
  }
  if (prior_) {
    // f0 − cᵀr + ½ rᵀDr on step first_ (variables 0..N−1): robot r its rows.
    Eigen::VectorXd rv(6 * n_robots);
    std::vector<Mat6> J(static_cast<std::size_t>(n_robots));
    for (int r = 0; r < n_robots; ++r) rv.segment<6>(6 * r) = BoxMinus(x[static_cast<std::size_t>(r)], prior_->x_lin[static_cast<std::size_t>(r)], &J[static_cast<std::size_t>(r)]);
    for (int r = 0; r < n_robots; ++r) {
      const std::size_t rs = static_cast<std::size_t>(r);
      const Vec6 Dr = prior_->D.middleRows<6>(6 * r) * rv;
      const Vec6 c = prior_->c.segment<6>(6 * r);
      L.cost[rs] += rv.segment<6>(6 * r).dot(0.5 * Dr - c) + (r == 0 ? prior_->f0 : 0);
      ops[rs] += 12L * 6 * n_robots;
      if (!jacobians) continue;
      e[rs].head<6>() -= J[rs].transpose() * (Dr - c);
      for (int j = 0; j < n_robots; ++j)
        add_block(r, j, J[rs].transpose() * prior_->D.block<6, 6>(6 * r, 6 * j) * J[static_cast<std::size_t>(j)]);
      ops[rs] += 4 * kBlock * 6 * n_robots;
    }
  }
  if (!jacobians) return L;  // the cost shares only
  L.rows.resize(static_cast<std::size_t>(n_robots));
  for (int r = 0; r < n_robots; ++r) {
    const std::size_t rs = static_cast<std::size_t>(r);
    RobotRows& rows = L.rows[rs];
    rows.robot = team_.robots()[rs];
    for (int s = 0; s < steps(); ++s)
      for (int i = 0; i < 6; ++i) rows.rows.push_back(6 * (s * n_robots + r) + i);
    rows.H.resize(6 * steps(), n());
    rows.H.setFromTriplets(trip[rs].begin(), trip[rs].end());
    rows.e = std::move(e[rs]);
    team_.Count(rows.robot, ops[rs]);
  }
  return L;
}

double DmapWindow::TeamCost(const std::vector<double>& shares) {
  std::vector<std::vector<double>> partial;
  for (double s : shares) partial.push_back({s});
  return team_.TreeSum(std::move(partial), true)[0];
}

double DmapWindow::System(Eigen::MatrixXd* H, Eigen::VectorXd* e) {
  const Linearized L = Linearize(WindowCost(), Values(), true, [](const CostEdge&) { return true; });
  *H = Eigen::MatrixXd::Zero(n(), n());
  *e = Eigen::VectorXd::Zero(n());
  double f = 0;
  for (std::size_t r = 0; r < L.rows.size(); ++r) {
    const Eigen::MatrixXd rows = L.rows[r].H;
    for (std::size_t i = 0; i < L.rows[r].rows.size(); ++i) {
      H->row(L.rows[r].rows[i]) = rows.row(static_cast<long>(i));
      (*e)[L.rows[r].rows[i]] = L.rows[r].e[static_cast<long>(i)];
    }
    f += L.cost[r];
  }
  team_.TakeOperations();
  return f;
}

SolveSummary DmapWindow::Solve() {
  const PoseGraphCost cost = WindowCost();
  const auto all = [](const CostEdge&) { return true; };
  std::vector<SE3> x = Values();
  Linearized L = Linearize(cost, x, true, all);
  double f = TeamCost(L.cost);
  SolveSummary s;
  s.initial_cost = f;
  s.termination = Termination::kMaxIterations;
  DcgOptions dcg;
  dcg.tolerance = options_.cg_tolerance;
  dcg.preconditioner = options_.cg_preconditioner;
  dcg.max_iterations = options_.cg_iterations == -1 ? N() : options_.cg_iterations;
  double lambda = options_.initial_lambda;
  while (s.iterations < options_.max_iterations) {
    const DcgResult d = DistributedConjugateGradient(L.rows, n(), lambda, dcg, &team_);
    ++s.iterations;
    s.linear_iterations += d.iterations;
    if (d.iterations == 0) {  // e = 0: x is a critical point
      s.termination = Termination::kGradientTolerance;
      break;
    }
    std::vector<SE3> x_new(x.size());
    for (std::size_t v = 0; v < x.size(); ++v) x_new[v] = Retract(x[v], d.dx.segment<6>(6 * static_cast<long>(v)));
    const double f_new = TeamCost(Linearize(cost, x_new, false, all).cost);
    if (!(f_new < f)) {  // Alg. 1 lines 4–5
      lambda *= 10;
      if (lambda > 1e16) {
        s.termination = Termination::kNoProgress;
        break;
      }
      continue;
    }
    lambda /= 10;  // lines 7–8
    const double decrease = f - f_new;
    x = std::move(x_new);
    f = f_new;
    L = Linearize(cost, x, true, all);
    if (decrease <= options_.relative_decrease * (f + decrease)) {
      s.termination = Termination::kFunctionTolerance;
      break;
    }
  }
  SetValues(x);
  s.final_cost = f;
  double gg = 0;
  for (const RobotRows& r : L.rows) gg += r.e.squaredNorm();
  s.final_gradient_norm = std::sqrt(gg);
  return s;
}

void DmapWindow::Marginalize(int count) {
  MRLOC_CHECK(count >= 0 && count < steps(), "marginalizing " << count << " of " << steps() << " steps");
  for (int i = 0; i < count; ++i) MarginalizeOldest();
}

void DmapWindow::MarginalizeOldest() {
  const int n_robots = N(), m = 6 * n_robots;
  const std::vector<SE3> x = Values();
  const auto oldest = [&](const CostEdge& e) {
    return (e.u != kGroundedIndex && e.u < n_robots) || (e.v != kGroundedIndex && e.v < n_robots);
  };
  const Linearized L = Linearize(WindowCost(), x, true, oldest);
  // [A B c_m]: the rows of step k0, each from its robot; owner of each row.
  Eigen::MatrixXd M(m, 2 * m + 1);
  std::vector<int> owner(static_cast<std::size_t>(m));
  for (int r = 0; r < n_robots; ++r) {
    const RobotRows& rows = L.rows[static_cast<std::size_t>(r)];
    const Eigen::MatrixXd top = rows.H.topRows(6);
    MRLOC_CHECK(top.rightCols(n() - 2 * m).isZero(0), "a term of step k0 reaches beyond step k0 + 1");
    M.block(6 * r, 0, 6, 2 * m) = top.leftCols(2 * m);
    M.block(6 * r, 2 * m, 6, 1) = rows.e.head<6>();
    for (int i = 0; i < 6; ++i) owner[static_cast<std::size_t>(6 * r + i)] = rows.robot;
  }
  const Eigen::MatrixXd X = DistributedGaussJordan(std::move(M), owner, &team_);  // [A⁻¹B  A⁻¹c_m]
  // Table II steps 2–3, robot r its rows of step k0 + 1: Bᵀ's rows there are its own k0 rows' B
  // columns, which only its own motion term fills.
  MarginalPrior next;
  next.D.resize(m, m);
  next.c.resize(m);
  std::vector<std::vector<double>> partial(static_cast<std::size_t>(n_robots));
  for (int r = 0; r < n_robots; ++r) {
    const RobotRows& rows = L.rows[static_cast<std::size_t>(r)];
    const Eigen::MatrixXd below = rows.H.middleRows(6, 6);  // rows of (r, k0 + 1): [Bᵀ D_1m ...]
    Eigen::MatrixXd Bt = below.leftCols(m);
    const Mat6 Bt_own = Bt.block<6, 6>(0, 6 * r);
    Bt.block<6, 6>(0, 6 * r).setZero();
    MRLOC_CHECK(Bt.isZero(0), "robot " << rows.robot << "'s step k0 + 1 couples to another robot's step k0");
    next.D.middleRows(6 * r, 6) = below.middleCols(m, m) - Bt_own * X.block(6 * r, 0, 6, m);
    next.c.segment<6>(6 * r) = rows.e.segment<6>(6) - Bt_own * X.block<6, 1>(6 * r, m);
    team_.Count(rows.robot, 2 * kBlock * (m + 1) + 6L * (m + 1));
    // f_old and c_mᵀA⁻¹c_m, summed to the root.
    partial[static_cast<std::size_t>(r)] = {L.cost[static_cast<std::size_t>(r)],
                                             rows.e.head<6>().dot(X.block<6, 1>(6 * r, m))};
    team_.Count(rows.robot, 12);
  }
  const std::vector<double> sums = team_.TreeSum(std::move(partial), false);
  next.f0 = sums[0] - 0.5 * sums[1];
  next.x_lin = x_[1];
  for (int r = 0; r < n_robots; ++r) marginalized_[{team_.robots()[static_cast<std::size_t>(r)], first_}] = x_[0][static_cast<std::size_t>(r)];
  prior_ = std::move(next);
  x_.pop_front();
  rows_.pop_front();
  ++first_;
}

std::map<int, CommStats> DmapWindow::TakeSent() {
  std::map<int, CommStats> sent = team_.TakeSent();
  for (const auto& [robot, c] : data_.TakeStats()) {
    sent[robot].messages += c.messages;
    sent[robot].numbers += c.numbers;
  }
  return sent;
}

Dmap::Dmap(DmapOptions options, const char* who) : options_(std::move(options)), who_(who) { options_.Validate(who_); }

void Dmap::Reset(const Priors& priors) { window_.emplace(options_, priors); }

StepOutput Dmap::Step(const StepInput& in) {
  MRLOC_CHECK(window_, "Step before Reset");
  RequireCovariances(in, who_, "its MAP cost (Nerurkar 2009, eq. (4))");
  StepOutput out;
  out.landmarks_gated = window_->AddStep(in);
  const bool full = options_.window > 0 && window_->steps() >= options_.window;
  if ((in.k + 1) % options_.solve_every == 0 || full) out.solves.push_back(window_->Solve());
  for (int robot : window_->robots()) out.T_0i[robot] = window_->Pose(robot, in.k);
  if (full) window_->Marginalize(options_.marginalize_every);
  out.sent = window_->TakeSent();
  out.operations = window_->team().TakeOperations();
  return out;
}

std::optional<PoseTable> Dmap::Smoothed() const {
  if (!window_) return std::nullopt;
  PoseTable table = window_->marginalized();
  for (int k = window_->first_step(); k <= window_->last_step(); ++k)
    for (int robot : window_->robots()) table[{robot, k}] = window_->Pose(robot, k);
  return table;
}

}  // namespace mrloc
