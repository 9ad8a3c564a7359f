// The estimator registry (estimate/registry.h): one entry per estimator, its name the class's,
// its traits what the estimator reports, its options at their defaults valid.
#include <gtest/gtest.h>

#include <set>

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

}  // namespace
}  // namespace mrloc
