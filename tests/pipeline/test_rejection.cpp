// Outlier accounting through the binary (pipeline/rejection.h, sweep_table.h): a labelled
// estimator configuration, OUT.rejected.csv against the planted outliers, batch's precision and
// recall, and the breakdown value of a sweep.
#include <gtest/gtest.h>

#include <cmath>

#include "common/test_util.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "pipeline/sweep_table.h"

namespace mrloc {
namespace {

void WriteContaminated(const std::filesystem::path& dir, std::uint64_t seed) {
  SimOptions o;
  o.robots = 4;
  o.steps = 25;
  o.outlier_fraction = 0.3;
  WriteMeasurementSet(dir, Simulate(o, seed));
}

TEST(Rejection, LabelledGncConfigurationListsExactlyThePlantedRows) {
  test::TempDir tmp;
  WriteContaminated(tmp / "s", 3);
  test::WriteText(tmp / "c.yaml", "drpgo:\n  epsilon: 1e-11\ndrpgo@gnc:\n  robust_loss: gnc_tls\n");
  const auto r = test::RunMrloc("estimate " + (tmp / "s").string() + " --estimator drpgo@gnc --config " +
                                (tmp / "c.yaml").string() + " --out " + (tmp / "e.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string summary = test::ReadText(tmp / "e.summary.yaml");
  EXPECT_NE(summary.find("drpgo@gnc:"), std::string::npos);
  EXPECT_NE(summary.find("robust_loss: gnc_tls"), std::string::npos);
  EXPECT_NE(summary.find("epsilon: 1e-11"), std::string::npos);  // the base section applies too
  // Every listed row is rejected and planted, and every planted row is listed.
  const std::string rejected = test::ReadText(tmp / "e.rejected.csv");
  const std::string outliers = test::ReadText(tmp / "s" / "outliers.csv");
  long lines = 0, planted = 0;
  for (std::size_t at = 0; (at = rejected.find('\n', at)) != std::string::npos; ++at) ++lines;
  for (std::size_t at = 0; (at = outliers.find('\n', at)) != std::string::npos; ++at) ++planted;
  EXPECT_EQ(lines, planted);
  std::size_t count = 0;
  for (std::size_t at = 0; (at = rejected.find(",1,1\n", at)) != std::string::npos; ++at) ++count;
  EXPECT_EQ(static_cast<long>(count), planted - 1);
  EXPECT_NE(summary.find("inter_robot: {pose: " + std::to_string(planted - 1) + "}"), std::string::npos) << summary;

  // The plain drpgo rejects nothing, and says so beside the planted rows.
  const auto p = test::RunMrloc("estimate " + (tmp / "s").string() + " --estimator drpgo --out " + (tmp / "p.csv").string());
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_EQ(test::ReadText(tmp / "p.rejected.csv").find(",1,1\n"), std::string::npos);
  EXPECT_NE(test::ReadText(tmp / "p.summary.yaml").find("inter_robot: {}"), std::string::npos);
}

TEST(Rejection, LabelsNeedTheirSectionAndAWellFormedName) {
  test::TempDir tmp;
  WriteContaminated(tmp / "s", 3);
  test::WriteText(tmp / "c.yaml", "drpgo:\n  epsilon: 1e-9\n");
  const auto r = test::RunMrloc("estimate " + (tmp / "s").string() + " --estimator drpgo@gnc --config " +
                                (tmp / "c.yaml").string() + " --out " + (tmp / "e.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("needs a section 'drpgo@gnc'"), std::string::npos) << r.err;
  const auto bad = test::RunMrloc("estimate " + (tmp / "s").string() + " --estimator 'drpgo@' --out " + (tmp / "e.csv").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("unknown estimator 'drpgo@'"), std::string::npos) << bad.err;
  // A labelled section whose base is no estimator is an unknown section.
  test::WriteText(tmp / "d.yaml", "nosuch@x:\n  epsilon: 1\n");
  const auto sec = test::RunMrloc("estimate " + (tmp / "s").string() + " --estimator drpgo --config " +
                                  (tmp / "d.yaml").string() + " --out " + (tmp / "e.csv").string());
  EXPECT_EQ(sec.exit_code, 2);
  EXPECT_NE(sec.err.find("unknown section 'nosuch@x'"), std::string::npos) << sec.err;
}

TEST(Rejection, BatchReportsPrecisionAndRecallAgainstThePlantedRows) {
  test::TempDir tmp;
  WriteContaminated(tmp / "trial_0000", 3);
  WriteContaminated(tmp / "trial_0001", 4);
  test::WriteText(tmp / "c.yaml", "drpgo@gnc:\n  robust_loss: gnc_tls\n");
  const auto r = test::RunMrloc("batch " + (tmp / "trial_0000").string() + " " + (tmp / "trial_0001").string() +
                                " --estimators drpgo,drpgo@gnc --config " + (tmp / "c.yaml").string() + " --out " +
                                (tmp / "b").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = test::ReadText(tmp / "b" / "rejection.csv");
  EXPECT_NE(csv.find("as-is,drpgo,2,0,"), std::string::npos) << csv;       // nothing rejected: no precision
  EXPECT_NE(csv.find(",1.000,1.000\n"), std::string::npos) << csv;          // drpgo@gnc: all, and only, the planted
  EXPECT_NE(test::ReadText(tmp / "b" / "summary.md").find("| as-is | drpgo@gnc | 2 |"), std::string::npos);
}

// A two-value outlier sweep end to end: final.csv has every (value, estimator) with the rejection
// totals of that value's batch, and summary.md the breakdown table.
TEST(SweepTable, ReproduceWritesTheFinalStepAgainstTheSweep) {
  test::TempDir tmp;
  test::WriteText(tmp / "s.yaml",
                  "study:\n  title: t\n  trials: 2\n  sweep: outlier_fraction\n  values: [0, 0.3]\n"
                  "  estimators: [drpgo, drpgo@gnc]\n  robot: 0\n  metrics: [rms]\n  bootstrap: 20\n  crlb: false\n"
                  "simulate:\n  robots: 4\n  steps: 10\ndrpgo@gnc:\n  robust_loss: gnc_tls\n");
  const auto r = test::RunMrloc("reproduce " + (tmp / "s.yaml").string() + " --out " + (tmp / "o").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = test::ReadText(tmp / "o" / "final.csv");
  EXPECT_EQ(csv.rfind("outlier_fraction,variant,estimator,rms,rms_lo,rms_hi,rejected,outliers,precision,recall\n", 0), 0u) << csv;
  EXPECT_NE(csv.find("\n0,as-is,drpgo,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n0.3,as-is,drpgo,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",1.000,1.000\n"), std::string::npos) << csv;  // drpgo@gnc at 0.3
  EXPECT_TRUE(std::filesystem::exists(tmp / "o" / "final.png"));
  EXPECT_TRUE(std::filesystem::exists(tmp / "o" / "final-drpgo.png"));
  EXPECT_TRUE(std::filesystem::exists(tmp / "o" / "rejection-drpgo.png"));  // drpgo@gnc rejects at 0.3
  EXPECT_NE(test::ReadText(tmp / "o" / "summary.md").find("| drpgo@gnc | "), std::string::npos);
}

TEST(SweepTable, BreakdownIsTheFirstValueAboveTwiceTheFirstError) {
  auto pt = [](std::string v, double rms) { return FinalPoint{v, "as-is", "x", rms, rms, rms, "", "", "", ""}; };
  EXPECT_EQ(BreakdownValue({pt("0", 1.0), pt("0.1", 1.5), pt("0.2", 2.0), pt("0.3", 2.5), pt("0.4", 9)}), "0.3");
  EXPECT_EQ(BreakdownValue({pt("0", 1.0), pt("0.1", 2.0)}), "");
  const std::string md = FinalMarkdown({pt("0", 1.0), pt("0.5", 3.0)}, "outlier_fraction");
  EXPECT_NE(md.find("| x | 0.5 |"), std::string::npos) << md;
  const auto series = FinalSeries({pt("0", 1.0), pt("0.5", 3.0)}, true);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series[0].x, (std::vector<double>{0, 0.5}));
  EXPECT_EQ(series[0].lo.size(), 2u);  // the interval as the curve's band
}

// Grouped by base estimator: dr dashed in each group (and in none of its own), a curve's band its
// interval, precision and recall in the curve's colour, NaN where rejection.csv has no ratio, the
// cap twice dr's largest error; a curve that rejects nothing (plain rpgo: no precision, recall 0)
// is not in the rejection figure, and a group where nothing rejects has none.
TEST(SweepTable, FiguresGroupEachBaseEstimatorWithDeadReckoning) {
  auto pt = [](std::string v, std::string e, double rms, std::string precision = "", std::string recall = "") {
    return FinalPoint{v, "as-is", e, rms, rms - 0.1, rms + 0.1, "", "", precision, recall};
  };
  const auto figures = FinalFigures({pt("0", "dr", 2), pt("0", "rpgo", 1), pt("0", "rpgo@gnc", 1), pt("0", "epgo", 1),
                                     pt("0.5", "dr", 3), pt("0.5", "rpgo", 5, "", "0"), pt("0.5", "rpgo@gnc", 1.2, "0.9", "0.8"),
                                     pt("0.5", "epgo", 2)},
                                    "dr");
  ASSERT_EQ(figures.size(), 2u);
  const FinalFigure& rpgo = figures[0];
  EXPECT_EQ(rpgo.base, "rpgo");
  EXPECT_DOUBLE_EQ(rpgo.y_cap, 6.0);
  ASSERT_EQ(rpgo.rms.size(), 3u);
  EXPECT_EQ(rpgo.rms[0].label, "dr");
  EXPECT_EQ(rpgo.rms[0].style, LineStyle::kDashed);
  EXPECT_TRUE(rpgo.rms[0].lo.empty());
  EXPECT_EQ(rpgo.rms[2].label, "rpgo@gnc");
  EXPECT_EQ(rpgo.rms[2].hi, (std::vector<double>{1.1, 1.3}));
  ASSERT_EQ(rpgo.rejection.size(), 2u);
  EXPECT_EQ(rpgo.rejection[0].label, "rpgo@gnc precision");
  EXPECT_TRUE(std::isnan(rpgo.rejection[0].y[0]));
  EXPECT_DOUBLE_EQ(rpgo.rejection[0].y[1], 0.9);
  EXPECT_DOUBLE_EQ(rpgo.rejection[1].y[1], 0.8);
  EXPECT_EQ(rpgo.rejection[1].style, LineStyle::kDashed);
  EXPECT_EQ(rpgo.rejection[0].colour, rpgo.rms[2].colour);
  EXPECT_NE(rpgo.rms[1].colour, rpgo.rms[2].colour);
  EXPECT_EQ(figures[1].base, "epgo");
  EXPECT_TRUE(figures[1].rejection.empty());
}

// The share of the gap by hand: from = 2.0 m, the best of `to` 1.0 m (c2 beats c1), so X = 1.5 m
// closes 50 % and X = 2.5 m −50 %; at the second value from is already the best (no gap: "–").
TEST(SweepTable, GapShareIsTheFractionOfTheGapToTheBestReference) {
  auto pt = [](std::string v, std::string e, double rms) { return FinalPoint{v, "pose", e, rms, rms, rms, "", "", "", ""}; };
  const std::vector<FinalPoint> points{pt("1", "from", 2.0), pt("1", "c1", 1.2), pt("1", "c2", 1.0),
                                       pt("1", "x", 1.5),    pt("1", "y", 2.5),  pt("2", "from", 1.0),
                                       pt("2", "c1", 1.5),   pt("2", "c2", 1.1), pt("2", "x", 0.5)};
  const std::string md = GapMarkdown(points, "dT", "from", {"c1", "c2"});
  EXPECT_NE(md.find("| curve | dT = 1 | dT = 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| pose x | 50 % | – |"), std::string::npos) << md;
  EXPECT_NE(md.find("| pose y | -50 % | – |"), std::string::npos) << md;
  EXPECT_NE(md.find("| pose gap [m] | 1 | -0.1 |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| pose c1 |"), std::string::npos) << md;  // the references have no row
}

// gap_from and gap_to: together, with a sweep, and among the study's estimators.
TEST(SweepTable, GapKeysAreValidated) {
  test::TempDir tmp;
  auto run = [&](const std::string& gap) {
    test::WriteText(tmp / "s.yaml", "study:\n  title: t\n  trials: 1\n  sweep: robots\n  values: [2]\n"
                                    "  estimators: [dr, drpgo, ekf]\n  crlb: false\n" + gap + "simulate:\n  steps: 5\n");
    return test::RunMrloc("reproduce " + (tmp / "s.yaml").string() + " --out " + (tmp / "o").string());
  };
  EXPECT_NE(run("  gap_from: drpgo\n").err.find("gap_from and gap_to go together"), std::string::npos);
  EXPECT_NE(run("  gap_from: drpgo\n  gap_to: [rpgo]\n").err.find("gap_to 'rpgo'"), std::string::npos);
  const auto ok = run("  gap_from: drpgo\n  gap_to: [ekf]\n");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(test::ReadText(tmp / "o" / "summary.md").find("Share of the gap each estimator closes between drpgo"),
            std::string::npos);
}

}  // namespace
}  // namespace mrloc
