// rpgo's solver certified through the binary (issue 21): a noisy g2o graph imported and solved
// is certified, with the summary's objective equal to SE-Sync's F recomputed here from the
// estimate and the file; a set with bearing rows is refused with one line and exit 2.
#include <gtest/gtest.h>

#include <random>

#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"

namespace mrloc {
namespace {

// The value after `key: ` in a YAML text (first occurrence).
double YamlNumber(const std::string& text, const std::string& key) {
  const auto at = text.find(key + ": ");
  EXPECT_NE(at, std::string::npos) << key;
  return at == std::string::npos ? 0 : std::stod(text.substr(at + key.size() + 2));
}

TEST(CertifiedCli, ANoisyG2oGraphIsSolvedAndCertified) {
  test::TempDir tmp;
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0, 1);
  const int N = 12;
  std::vector<SE3> truth;
  for (int i = 0; i < N; ++i)
    truth.push_back(i == 0 ? SE3() : truth.back() * SE3::Exp((Vec6() << 1, 0.2 * n(rng), 0.1 * n(rng), 0.1 * n(rng), 0.1 * n(rng), 0.5).finished()));
  std::string g2o;
  for (int i = 0; i < N; ++i) g2o += "VERTEX_SE3:QUAT " + std::to_string(i) + test::G2oPoseCells(truth[static_cast<std::size_t>(i)]) + "\n";
  const double sr = 0.01, sp = 0.02;  // rotation and translation noise (rad, m), the information's
  const std::string info = " " + FormatDouble(1 / (sp * sp)) + " 0 0 0 0 0 " + FormatDouble(1 / (sp * sp)) + " 0 0 0 0 " +
                           FormatDouble(1 / (sp * sp)) + " 0 0 0 " + FormatDouble(1 / (sr * sr)) + " 0 0 " +
                           FormatDouble(1 / (sr * sr)) + " 0 " + FormatDouble(1 / (sr * sr));
  std::vector<std::tuple<int, int, SE3>> edges;
  for (int i = 0; i < N; ++i)
    for (const int j : {i + 1, i + 4})
      if (j < N) {
        const Vec6 xi = (Vec6() << sp * n(rng), sp * n(rng), sp * n(rng), sr * n(rng), sr * n(rng), sr * n(rng)).finished();
        edges.emplace_back(i, j, truth[static_cast<std::size_t>(i)].Inverse() * truth[static_cast<std::size_t>(j)] * SE3::Exp(xi));
        g2o += "EDGE_SE3:QUAT " + std::to_string(i) + " " + std::to_string(j) + test::G2oPoseCells(std::get<2>(edges.back())) + info + "\n";
      }
  test::WriteText(tmp / "g.g2o", g2o);
  ASSERT_EQ(test::RunMrloc("import g2o " + test::Q(tmp / "g.g2o") + " --out " + test::Q(tmp / "set")).exit_code, 0);
  test::WriteText(tmp / "c.yaml", "rpgo:\n  solver: certified\n  weighting: covariance\n  init: chordal\n");
  const auto est = test::RunMrloc("estimate " + test::Q(tmp / "set") + " --estimator rpgo --config " + test::Q(tmp / "c.yaml") + " --out " +
                            test::Q(tmp / "rpgo.csv"));
  ASSERT_EQ(est.exit_code, 0) << est.err;
  const std::string summary = test::ReadText(tmp / "rpgo.summary.yaml");
  EXPECT_NE(summary.find("solver: certified"), std::string::npos) << summary;
  EXPECT_NE(summary.find("last_certified: true"), std::string::npos) << summary;
  EXPECT_EQ(YamlNumber(summary, "  certified"), 1);
  EXPECT_LT(YamlNumber(summary, "max_relative_suboptimality_bound"), 1e-5);
  // F of the estimate, from the file's edges (κ = 3/(2·3σr²), τ = 3/(3σp²)), without the
  // import's priors (the anchor's holds exactly; the others' weigh 1e-12).
  const PoseTable solved = ReadPoseTable(tmp / "rpgo.csv");
  double F = 0;
  for (const auto& [i, j, Z] : edges) {
    const SE3& Ti = solved.at({i + 1, 0});
    const SE3& Tj = solved.at({j + 1, 0});
    F += 1 / (2 * sr * sr) * (Tj.rotation().matrix() - Ti.rotation().matrix() * Z.rotation().matrix()).squaredNorm() +
         1 / (sp * sp) * (Tj.translation() - Ti.translation() - Ti.rotation().matrix() * Z.translation()).squaredNorm();
  }
  EXPECT_NEAR(YamlNumber(summary, "last_objective"), F, 1e-6 * F);
  EXPECT_GT(F, 1);  // the noise is there: F ≈ the number of residuals, 6 per edge
}

TEST(CertifiedCli, BearingRowsAreRefusedWithOneLine) {
  test::TempDir tmp;
  SimOptions o;
  o.robots = 2;
  o.steps = 3;
  o.type = MeasurementType::kBearing;
  WriteMeasurementSet(tmp / "set", Simulate(o, 1));
  test::WriteText(tmp / "c.yaml", "rpgo:\n  solver: certified\n");
  const auto r = test::RunMrloc("estimate " + test::Q(tmp / "set") + " --estimator rpgo --config " + test::Q(tmp / "c.yaml") + " --out " +
                          test::Q(tmp / "rpgo.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("pose edges only"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
}  // namespace mrloc
