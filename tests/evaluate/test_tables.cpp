// Per-robot errors, percentile-bootstrap means and the tables, against brute force and closed
// forms.
#include <gtest/gtest.h>

#include <cmath>

#include "evaluate/bootstrap.h"
#include "evaluate/errors.h"
#include "evaluate/tables.h"

namespace mrloc {
namespace {

PoseError E(int robot, int k, double ex) {
  PoseError e;
  e.id = PoseId{robot, k};
  e.e_t = Vec3(ex, 0, 0);
  return e;
}

TEST(PerRobotErrors, FinalStepAndMeanPerRobot) {
  const auto s = PerRobotErrors({E(1, 0, 0.0), E(2, 0, 1.0), E(1, 1, -2.0), E(2, 1, 3.0), E(1, 2, 4.0)});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.at(1).final_k, 2);
  EXPECT_DOUBLE_EQ(s.at(1).final, 4.0);
  EXPECT_DOUBLE_EQ(s.at(1).mean, 2.0);  // (0 + 2 + 4) / 3
  EXPECT_EQ(s.at(1).n, 3);
  EXPECT_EQ(s.at(2).final_k, 1);
  EXPECT_DOUBLE_EQ(s.at(2).mean, 2.0);
}

TEST(Percentile, InterpolatesBetweenOrderStatistics) {
  std::vector<double> v{4, 1, 3, 2, 5};
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 1);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 3);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.625), 3.5);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 5);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(Percentile(none, 0.5)));
}

TEST(BootstrapMeans, IntervalAroundTheMeanAndNarrowingWithSamples) {
  // Without replicates, or with one sample, the interval is the mean.
  auto m = BootstrapMeans({{1, 2, 3, 6}}, 0, 1);
  EXPECT_DOUBLE_EQ(m[0].mean, 3);
  EXPECT_DOUBLE_EQ(m[0].lo, 3);
  EXPECT_DOUBLE_EQ(m[0].hi, 3);
  // Constant samples: a zero-width interval; the same resamples for both columns.
  m = BootstrapMeans({{2, 2, 2}, {0, 1, 2}}, 100, 7);
  EXPECT_DOUBLE_EQ(m[0].lo, 2);
  EXPECT_DOUBLE_EQ(m[0].hi, 2);
  EXPECT_LT(m[1].lo, 1);
  EXPECT_GT(m[1].hi, 1);
  EXPECT_GE(m[1].lo, 0);
  EXPECT_LE(m[1].hi, 2);
  // The width of a mean's interval shrinks as 1/√n: 16 times the samples, about a quarter.
  std::vector<double> small, large;
  for (int i = 0; i < 25; ++i) small.push_back(i % 5);
  for (int i = 0; i < 400; ++i) large.push_back(i % 5);
  const auto a = BootstrapMeans({small}, 2000, 3)[0], b = BootstrapMeans({large}, 2000, 3)[0];
  const double ratio = (a.hi - a.lo) / (b.hi - b.lo);
  EXPECT_NEAR(ratio, 4.0, 0.8);
  // Deterministic in the seed.
  EXPECT_EQ(BootstrapMeans({small}, 50, 9)[0].lo, BootstrapMeans({small}, 50, 9)[0].lo);
}

TEST(Tables, RunErrorTableHasARowPerEstimateAndDashesForMissingRobots) {
  RunErrorRow a{"dr", "none", {{1, {3, 0.5, 0.25, 4}}}};
  const std::string md = RunErrorTable({1, 2}, {a});
  EXPECT_NE(md.find("| estimate | measurements | robot 1 final (m) | robot 1 mean (m) | robot 2 final (m)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| dr | none | 0.500 | 0.250 | – | – |"), std::string::npos) << md;
}

TEST(Tables, SummaryTablesShowTheChosenRobotAndSteps) {
  GroupStatistics g{"pose", "rpgo", {}, {}};
  for (int k = 0; k < 3; ++k)
    for (int robot = 1; robot <= 2; ++robot) {
      BootstrapStatistics::Row r;
      r.point.id = PoseId{robot, k};
      r.point.n = 5;
      r.point.bias = 0.1 * k + robot;
      g.rows.push_back(r);
    }
  const std::string md = SummaryMarkdown({g}, 2, {0, 2}, 5);
  EXPECT_NE(md.find("| pose/rpgo | 0 | 5 | 2 "), std::string::npos) << md;
  EXPECT_NE(md.find("| pose/rpgo | 2 | 5 | 2.2 "), std::string::npos) << md;
  EXPECT_EQ(md.find("| pose/rpgo | 1 |"), std::string::npos) << md;
  const std::string tex = SummaryLatex({g}, 2, {2});
  EXPECT_NE(tex.find("pose & rpgo & 2 & 5 & 2.200"), std::string::npos) << tex;
  const std::string csv = SummaryCsv({g});
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // header and 6 rows
}

}  // namespace
}  // namespace mrloc
