// The estimator registry (estimate/registry.h): one entry per estimator, its name the class's,
// its traits what the estimator reports, its options at their defaults valid.
#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "common/pair_messages.h"
#include "estimate/common/error.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/registry.h"

namespace mrloc {
namespace {

TEST(Registry, EveryEntryBuildsItsEstimator) {
  std::set<std::string_view> names;
  for (const EstimatorEntry& e : Estimators()) {
    EXPECT_TRUE(names.insert(e.name).second) << e.name << " registered twice";
    EXPECT_FALSE(e.description.empty()) << e.name;
    auto options = e.default_options();
    EXPECT_NO_THROW(options->Validate()) << e.name;
    const auto est = options->Make();
    EXPECT_EQ(est->Name(), e.name);
    EXPECT_EQ(DescribeTraits(est->Traits()), DescribeTraits(e.traits)) << e.name;
    EXPECT_EQ(FindEstimator(e.name), &e);
  }
  EXPECT_EQ(FindEstimator("nope"), nullptr);
  try {
    GetEstimator("nope");
    FAIL();
  } catch (const UsageError& err) {
    EXPECT_EQ(std::string(err.what()), "unknown estimator 'nope' (known: dr, drpgo, drpgo-cov, depgo, rpgo, epgo, iekf, mrpt, dmap, dmap-approx, ekf, ci-ekf, sci-ekf, cc-ekf)");
  }
}

TEST(Registry, TraitsOrderAndDefaults) {
  EXPECT_FALSE(GetEstimator("dr").traits.uses_inter_robot);
  EXPECT_TRUE(GetEstimator("drpgo").traits.distributed);
  EXPECT_EQ(DescribeTraits(GetEstimator("rpgo").traits), "inter-robot, landmarks, covariance");
  EXPECT_EQ(DescribeTraits(EstimatorTraits{.uses_inter_robot = false}), "none");
  EXPECT_EQ(DefaultEstimators(), (std::vector<std::string>{"dr", "drpgo", "rpgo"}));
  EXPECT_EQ(InRegistryOrder({"rpgo", "x", "dr"}), (std::vector<std::string>{"dr", "rpgo", "x"}));
  // A pose-only estimator runs on the pose variants only; the others on every variant.
  EXPECT_TRUE(GetEstimator("mrpt").traits.pose_only);
  EXPECT_TRUE(RunsOnVariant("mrpt", "pose"));
  EXPECT_TRUE(RunsOnVariant("mrpt", "as-is"));
  EXPECT_FALSE(RunsOnVariant("mrpt", "bearing"));
  EXPECT_FALSE(RunsOnVariant("mrpt", "pose+landmarks"));
  EXPECT_TRUE(RunsOnVariant("rpgo", "bearing"));
}

TEST(Fields, EnumNamesRoundTrip) {
  EXPECT_EQ(JoinChoices(kRpgoSolverNames), "levenberg_marquardt, gradient_descent, incremental or certified");
}

// Holds the priors and reports covariance `bad` for robot 2 from step `from` on (the identity
// before): a filter that breaks down numerically part way.
class BreaksDown final : public Estimator {
 public:
  BreaksDown(Mat6 bad, int from) : bad_(bad), from_(from) {}
  std::string Name() const override { return "breaks-down"; }
  EstimatorTraits Traits() const override { return {}; }
  void Reset(const Priors& priors) override { T_ = priors.T_0i; }
  StepOutput Step(const StepInput& in) override {
    StepOutput out;
    out.T_0i = T_;
    for (const auto& [robot, T] : T_) out.cov[robot] = robot == 2 && in.k >= from_ ? bad_ : Mat6(Mat6::Identity());
    return out;
  }

 private:
  Mat6 bad_;
  int from_;
  std::map<int, SE3> T_;
};

// A covariance that the estimates file could not carry (docs/formats.md §2.1) fails the run,
// naming the estimator, robot and step, instead of an unreadable file that stops batch later.
TEST(RunEstimator, AnUnusableCovarianceFailsTheRunAndSaysWhere) {
  const MeasurementSet s = test::SetWithoutCovariances();  // 2 robots, steps 0..3
  Mat6 indefinite = Mat6::Identity();
  indefinite(4, 4) = -1e-3;
  Mat6 nan = Mat6::Identity();
  nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [bad, why] : {std::pair{indefinite, "not positive definite"}, std::pair{nan, "NaN"}}) {
    BreaksDown e(bad, 2);
    try {
      RunEstimator(e, s);
      ADD_FAILURE() << "no error for " << why;
    } catch (const std::runtime_error& err) {
      const std::string what = err.what();
      EXPECT_NE(what.find("breaks-down: robot 2's estimate at step 2 has an unusable covariance"), std::string::npos) << what;
      EXPECT_NE(what.find(why), std::string::npos) << what;
    }
  }
  BreaksDown fine(Mat6::Identity() * 1e-12, 0);  // tiny (a known prior) but usable
  const RunResult r = RunEstimator(fine, s);
  EXPECT_EQ(r.covariances.size(), 8u);
}

}  // namespace
}  // namespace mrloc
