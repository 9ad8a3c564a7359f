// `mrloc reproduce` on a tiny study: outputs, the values in effect, resumability, name lookup.
#include <gtest/gtest.h>

#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "pipeline/reproduce.h"

#include <cmath>
#include <map>

namespace mrloc {
namespace {

namespace fs = std::filesystem;

TEST(Reproduce, TinyStudyEndToEndAndResumable) {
  test::TempDir tmp;
  ReproduceRequest r;
  r.name = test::TestData("study/tiny.yaml").string();
  r.out = tmp / "out";
  r.jobs = 2;
  const ReproduceReport rep = RunReproduce(r, {});
  for (const char* f : {"summary.csv", "summary.md", "study.yaml", "bias.png", "rms.png"}) {
    EXPECT_TRUE(fs::exists(tmp / "out" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(tmp / "out/std.png"));  // not asked for
  // The simulator writes covariances, so the two-robot batch has a bound for the std plot; one
  // robot has no inter-robot row and no bound.
  EXPECT_TRUE(fs::exists(tmp / "out/robots=2/batch/crlb.csv"));
  EXPECT_FALSE(fs::exists(tmp / "out/robots=1/batch/crlb.csv"));
  // summary.csv: 2 sweep values × 2 estimators × 11 steps × robots (1, then 2).
  CsvReader s(tmp / "out/summary.csv", {"robots", "variant", "estimator", "k", "robot", "n"});
  int rows = 0;
  while (s.Next()) {
    ++rows;
    EXPECT_EQ(s.Int(5), 3);  // every trial counted
  }
  EXPECT_EQ(rows, 2 * 11 * 1 + 2 * 11 * 2);
  // With one robot D-RPGO is dead reckoning: identical rows for robots=1.
  EXPECT_NE(rep.markdown.find("| robots=1 dr | 10 |"), std::string::npos) << rep.markdown;
  const std::string y = test::ReadText(tmp / "out/study.yaml");
  EXPECT_NE(y.find("values: [1, 2]"), std::string::npos) << y;
  EXPECT_NE(y.find("# robots = 2\nsimulate:\n  robots: 2\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  epsilon: 1e-08"), std::string::npos) << y;
  // Rerun: no trial simulated again, no run repeated, same summary.
  const std::string before = test::ReadText(tmp / "out/summary.csv");
  RunReproduce(r, {});
  EXPECT_EQ(test::ReadText(tmp / "out/summary.csv"), before);
  EXPECT_NE(test::ReadText(tmp / "out/robots=2/batch/batch.yaml").find("runs_done: 0\n"), std::string::npos);
}

TEST(Reproduce, WholeTeamStudyPlotsTheTeamsRms) {
  test::TempDir tmp;
  ReproduceRequest r;
  r.name = test::TestData("study/tiny_team.yaml").string();
  r.out = tmp / "out";
  r.jobs = 2;
  const ReproduceReport rep = RunReproduce(r, {});
  EXPECT_TRUE(fs::exists(tmp / "out/rms.png"));
  EXPECT_TRUE(fs::exists(tmp / "out/rot_rms.png"));
  EXPECT_FALSE(fs::exists(tmp / "out/all/batch/crlb.csv"));  // crlb: false
  // The team's RMS² at k is the n-weighted mean of the robots' RMS² (batch's summary.csv).
  std::map<std::pair<std::string, int>, std::pair<double, double>> from_robots;  // Σ n·rms², Σ n
  CsvReader s(tmp / "out/all/batch/summary.csv", {"variant", "estimator", "k", "robot", "n", "bias", "bias_lo",
                                                  "bias_hi", "std", "std_lo", "std_hi", "rms", "rms_lo", "rms_hi",
                                                  "rot_rms", "rot_rms_lo", "rot_rms_hi"});
  while (s.Next()) {
    auto& a = from_robots[{std::string(s.Str(1)), s.Int(2)}];
    a.first += s.Int(4) * s.Double(11) * s.Double(11);
    a.second += s.Int(4);
  }
  CsvReader t(tmp / "out/summary.csv", {"value", "variant", "estimator", "k", "robot", "n", "bias", "bias_lo",
                                        "bias_hi", "std", "std_lo", "std_hi", "rms", "rms_lo", "rms_hi", "rot_rms",
                                        "rot_rms_lo", "rot_rms_hi"});
  int team_rows = 0;
  while (t.Next()) {
    if (t.Int(4) != 0) continue;  // the robots' rows, as batch's; robot 0 is the team
    EXPECT_EQ(t.Int(5), 12);  // 3 robots × 4 trials
    const auto& a = from_robots.at({std::string(t.Str(2)), t.Int(3)});
    EXPECT_NEAR(t.Double(12), std::sqrt(a.first / a.second), 1e-9 * (1 + t.Double(12)));
    if (t.Int(3) > 0) {
      EXPECT_LE(t.Double(13), t.Double(12));
      EXPECT_GE(t.Double(14), t.Double(12));
      EXPECT_GT(t.Double(15), 0);  // orientation errors
    }
    ++team_rows;
  }
  EXPECT_EQ(team_rows, 3 * 13);
  EXPECT_NE(rep.markdown.find("| ekf | 12 |"), std::string::npos) << rep.markdown;
  EXPECT_NE(rep.markdown.find("RMS orientation [rad]"), std::string::npos);
}

TEST(Reproduce, FindsShippedStudiesByName) {
  for (const char* n : {"knuth2013-fig4", "knuth2013-fig5", "knuth2013-fig6", "knuth2013-fig11"}) {
    const fs::path p = FindStudyConfig(n);
    EXPECT_TRUE(fs::exists(p)) << n;
    EXPECT_EQ(p.parent_path().filename(), "knuth2013");
  }
  for (const char* n : {"nerurkar2009-fig5", "nerurkar2009-fig6"}) {
    const fs::path p = FindStudyConfig(n);
    EXPECT_TRUE(fs::exists(p)) << n;
    EXPECT_EQ(p.parent_path().filename(), "nerurkar2009");
  }
  EXPECT_THROW(FindStudyConfig("knuth2013-fig99"), UsageError);
}

}  // namespace
}  // namespace mrloc
