// `mrloc reproduce` on a tiny study: outputs, the values in effect, resumability, name lookup.
#include <gtest/gtest.h>

#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "pipeline/reproduce.h"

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

TEST(Reproduce, FindsShippedStudiesByName) {
  for (const char* n : {"knuth2013-fig4", "knuth2013-fig5", "knuth2013-fig6", "knuth2013-fig11"}) {
    const fs::path p = FindStudyConfig(n);
    EXPECT_TRUE(fs::exists(p)) << n;
    EXPECT_EQ(p.parent_path().filename(), "knuth2013");
  }
  EXPECT_THROW(FindStudyConfig("knuth2013-fig99"), UsageError);
}

}  // namespace
}  // namespace mrloc
