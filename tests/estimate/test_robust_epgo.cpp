// Outlier rejection on EPGO's cost (epgo, depgo; docs/estimators.md, "Outlier rejection"): the
// scaled error, IRLS ending at a stationary point of the robust EPGO cost (central differences),
// GNC equal to the plain solution without outliers and to least squares on the inliers with them,
// and the χ² gate equal to rpgo's and drpgo's where they must agree.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "common/outlier_sets.h"
#include "estimate/estimators/depgo.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/epgo.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/noise.h"
#include "estimate/solvers/epgo_levenberg_marquardt.h"

namespace mrloc {
namespace {

using test::Contaminated;
using test::Inliers;
using test::MaxDifference;
using test::OutlierLines;
using test::RejectedLines;

// Σ_e ½ρ_e(‖W_e g_e‖²) at x, written out from robust.h's table (the signs aligned at `signs_at`).
double RobustEpgoCost(EpgoCost cost, std::span<const char> mask, const std::vector<QuatPose>& signs_at,
                      const std::vector<QuatPose>& x, const RobustOptions& o) {
  cost.AlignSigns(signs_at);
  double f = 0;
  for (std::size_t e = 0; e < cost.edges().size(); ++e) {
    const EpgoEdge& c = cost.edges()[e];
    EpgoResidual r;
    EvaluateEpgoEdge(c, c.u == kGroundedIndex ? c.fixed : x[c.u], c.v == kGroundedIndex ? c.fixed : x[c.v], false, &r);
    const double s = r.r.head(r.dim).squaredNorm();
    f += 0.5 * (mask[e] ? RobustRho(o.robust_loss, s, o.robust_scale * o.robust_scale) : s);
  }
  return f;
}

TEST(RobustEpgo, ScaledEdgeScalesTheErrorBySqrtW) {
  const MeasurementSet s = Simulate(Contaminated(0, MeasurementType::kPose), 1);
  const MeasurementGraph g = BuildGraph(s, 3);
  const EpgoGraphCost c = BuildEpgoCost(g, {});
  std::vector<QuatPose> x;
  for (const SE3& T : DeadReckoningValues(s, g).T_0u) x.push_back(QuatPose::FromSE3(T));
  const std::vector<QuatPose> vars(x.begin() + 1, x.end());  // node 0 is grounded
  for (const EpgoEdge& e : c.cost.edges()) {
    auto at = [&](int u) { return u == kGroundedIndex ? e.fixed : vars[u]; };
    EpgoResidual a, b;
    EvaluateEpgoEdge(e, at(e.u), at(e.v), false, &a);
    EvaluateEpgoEdge(ScaledEpgoEdge(e, 0.25), at(e.u), at(e.v), false, &b);
    ASSERT_EQ(a.dim, b.dim);
    EXPECT_LT((0.5 * a.r.head(a.dim) - b.r.head(b.dim)).norm(), 1e-15);
  }
}

// IRLS on EPGO's error ends where the robust cost's directional derivatives along random local
// coordinates of every node (epgo_cost.h's Plus) vanish, away from the plain solution.
TEST(RobustEpgo, HuberAndCauchyEndAtAStationaryPointOfTheRobustCost) {
  const MeasurementSet s = Simulate(Contaminated(0.2), 5);
  const MeasurementGraph g = BuildGraph(s, 12);
  const EpgoGraphCost c = BuildEpgoCost(g, {});
  std::vector<QuatPose> start;
  const std::vector<SE3> dr = DeadReckoningValues(s, g).T_0u;
  for (std::size_t u = 1; u < dr.size(); ++u) start.push_back(QuatPose::FromSE3(dr[u]));
  EpgoSolverOptions so;
  so.epsilon = 1e-12;
  so.function_tolerance = 0;
  for (RobustLoss loss : {RobustLoss::kHuber, RobustLoss::kCauchy}) {
    RobustOptions o;
    o.robust_loss = loss;
    o.weight_tolerance = 1e-12;
    std::vector<QuatPose> x = start;
    const std::vector<char> mask = RobustMask(g.edges(), o);
    const RobustResult rr = MinimizeRobustEpgo(c.cost, mask, &x, o, so);
    EXPECT_GT(rr.rounds, 2) << NameOf(loss);
    test::ExpectStationaryAlongRandomDirections(
        x.size(),
        [&](const std::vector<Vec6>& d, double t) {
          std::vector<QuatPose> y = x;
          for (std::size_t u = 0; u < y.size(); ++u) y[u] = Plus(x[u], t * d[u]);
          return RobustEpgoCost(c.cost, mask, x, y, o);
        },
        std::string(NameOf(loss)));
    std::vector<QuatPose> plain = start;
    EpgoCost pc = c.cost;
    MinimizeEpgo(&pc, &plain, so);
    double moved = 0;
    for (std::size_t u = 0; u < plain.size(); ++u) moved = std::max(moved, (plain[u].t - x[u].t).norm());
    EXPECT_GT(moved, 1e-3) << NameOf(loss);
  }
}

EpgoOptions Tight(RobustLoss loss) {
  EpgoOptions o;
  o.solver.epsilon = 1e-12;
  o.solver.function_tolerance = 0;
  o.robust.robust_loss = loss;
  return o;
}
EpgoOptions EpgoWith(RobustLoss loss) { return Tight(loss); }
DepgoOptions DepgoWith(RobustLoss loss) { return {Tight(loss)}; }

TEST(RobustEpgo, GncEqualsThePlainSolutionWithoutOutliers) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kPosition}) {
    const MeasurementSet set = Simulate(Contaminated(0, type), 5);
    Epgo plain(EpgoWith(RobustLoss::kNone)), gnc(EpgoWith(RobustLoss::kGncTls));
    Depgo dplain(DepgoWith(RobustLoss::kNone)), dgnc(DepgoWith(RobustLoss::kGncTls));
    for (auto [a, b] : {std::pair<Estimator*, Estimator*>{&plain, &gnc}, {&dplain, &dgnc}}) {
      const RunResult x = RunEstimator(*a, set), y = RunEstimator(*b, set);
      for (const auto& [id, T] : x.estimates) {  // bit for bit
        EXPECT_EQ(T.translation(), y.estimates.at(id).translation()) << ToString(type);
        EXPECT_EQ(T.rotation().matrix(), y.estimates.at(id).rotation().matrix()) << ToString(type);
      }
      EXPECT_TRUE(RejectedLines(y).empty()) << ToString(type);
    }
  }
}

// With 30 % planted outliers GNC-TLS rejects exactly the planted rows, and the estimates are those
// of the plain estimator on the inliers. depgo on pose rows only: a gross position row can turn a
// robot by π in D-EPGO's plain local solve, where GNC starts (EPGO's rotation error is bounded,
// epgo_cost.h; docs/estimators.md).
// Study: protects against GNC-TLS over EPGO keeping an outlier or losing an inlier.
TEST(RobustEpgoStudy, GncRejectsThePlantedRowsAndEqualsLeastSquaresOnTheInliers) {
  for (const auto& [type, seed] : {std::pair{MeasurementType::kPose, 1}, std::pair{MeasurementType::kPosition, 2}}) {
    const MeasurementSet set = Simulate(Contaminated(0.3, type), static_cast<std::uint64_t>(seed));
    ASSERT_GT(set.outliers->size(), 5u);
    const MeasurementSet clean = Inliers(set);
    Epgo gnc(EpgoWith(RobustLoss::kGncTls)), plain(EpgoWith(RobustLoss::kNone));
    Depgo dgnc(DepgoWith(RobustLoss::kGncTls)), dplain(DepgoWith(RobustLoss::kNone));
    std::vector<std::pair<Estimator*, Estimator*>> pairs{{&gnc, &plain}};
    if (type == MeasurementType::kPose) pairs.emplace_back(&dgnc, &dplain);
    for (auto [robust, least_squares] : pairs) {
      const std::string what = std::string(robust == &gnc ? "epgo " : "depgo ") + std::string(ToString(type));
      const RunResult r = RunEstimator(*robust, set);
      EXPECT_EQ(RejectedLines(r), OutlierLines(set)) << what;
      EXPECT_LT(MaxDifference(r.estimates, RunEstimator(*least_squares, clean).estimates), 1e-6) << what;
      EXPECT_GT(MaxDifference(RunEstimator(*least_squares, set).estimates, r.estimates), 0.1) << what;
    }
  }
}

// At k = 0 the warm start is the prior: epgo's gate rejects exactly rpgo's rows, and depgo's
// exactly drpgo's. Over a run at p = 0.999 epgo's gate catches 90 % of the planted rows or more.
TEST(RobustEpgo, Chi2GateAgreesWithRpgoAndDrpgo) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kPosition, MeasurementType::kBearing,
                               MeasurementType::kDistance}) {
    long rejected = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      SimOptions so = Contaminated(0.2, type);
      so.robots = 5;
      so.steps = 0;
      so.drop_fraction = 0;
      so.range = 100;
      const MeasurementSet set = Simulate(so, seed);
      EpgoOptions eo;
      eo.chi2_gate = 0.9;
      DepgoOptions deo;
      deo.chi2_gate = 0.9;
      RpgoOptions ro;
      ro.chi2_gate = 0.9;
      DrpgoOptions dro;
      dro.chi2_gate = 0.9;
      Epgo epgo(eo);
      Depgo depgo(deo);
      Rpgo rpgo(ro);
      Drpgo drpgo(dro);
      const std::set<long> r = RejectedLines(RunEstimator(rpgo, set));
      EXPECT_EQ(RejectedLines(RunEstimator(epgo, set)), r) << ToString(type) << " seed " << seed;
      EXPECT_EQ(RejectedLines(RunEstimator(depgo, set)), RejectedLines(RunEstimator(drpgo, set)))
          << ToString(type) << " seed " << seed;
      rejected += static_cast<long>(r.size());
    }
    EXPECT_GT(rejected, 0) << ToString(type);
  }
  const MeasurementSet bad = Simulate(Contaminated(0.3), 2);
  EpgoOptions eo;
  eo.chi2_gate = 0.999;
  Epgo epgo(eo);
  test::ExpectCatchesThePlantedRows(RunEstimator(epgo, bad), bad);
}

TEST(RobustEpgo, OptionsAreValidated) {
  EpgoOptions o;
  o.robust.gnc_factor = 1;
  EXPECT_THROW(o.Validate(), UsageError);
  o.robust.gnc_factor = 1.4;
  o.chi2_gate = 1;
  EXPECT_THROW(o.Validate(), UsageError);
  o.chi2_gate = 0;
  o.pcm = -0.5;
  EXPECT_THROW(o.Validate(), UsageError);
  DepgoOptions d;
  d.chi2_gate = 2;
  EXPECT_THROW(d.Validate(), UsageError);
  // A gate without covariances on the rows is refused with the estimator's name.
  MeasurementSet s = Simulate(Contaminated(0), 1);
  for (InterRobotRow& r : s.inter_robot) r.cov = Covariance();
  o.pcm = 0;
  o.chi2_gate = 0.9;
  Epgo epgo(o);
  try {
    RunEstimator(epgo, s);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("epgo: chi2_gate needs a covariance"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mrloc
