// Config files: every key validated in one place, errors with FILE:LINE, values in effect.
#include <gtest/gtest.h>

#include "common/test_util.h"
#include "estimate/common/error.h"
#include "pipeline/config.h"

namespace mrloc {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ReadsSimulateSectionAndWritesValuesInEffect) {
  test::TempDir tmp;
  test::WriteText(tmp / "c.yaml", "# comment\nsimulate:\n  robots: 3\n  range: 5.5\n  both_directions: true\n");
  const SimOptions o = LoadSimulateOptions(tmp / "c.yaml");
  EXPECT_EQ(o.robots, 3);
  EXPECT_EQ(o.range, 5.5);
  EXPECT_TRUE(o.both_directions);
  EXPECT_EQ(o.steps, SimOptions{}.steps);
  const std::string y = SimulateOptionsYaml(o);
  EXPECT_NE(y.find("  robots: 3\n"), std::string::npos);
  EXPECT_NE(y.find("  range: 5.5\n"), std::string::npos);
  EXPECT_NE(y.find("  dt: 0.2\n"), std::string::npos);
}

TEST(Config, RejectsUnknownKeysSectionsTypesAndInvalidValues) {
  test::TempDir tmp;
  const auto f = tmp / "c.yaml";
  test::WriteText(f, "simulate:\n  robots: 3\n  robtos: 4\n");
  EXPECT_EQ(ErrorOf([&] { LoadSimulateOptions(f); }),
            f.string() + ":3: unknown key 'robtos' in section 'simulate' (known: robots, steps, dt, "
            "path, speed, radius, spacing, climb, amplitude, period, path_seed, range, drop_fraction, "
            "neighbour_seed, both_directions, type, rotation_noise, odom_rot_sigma, meas_rot_sigma, "
            "odom_kappa, meas_kappa, odom_trans_sigma, meas_trans_sigma, distance_sigma, "
            "initial_rot_sigma, initial_trans_sigma)");
  test::WriteText(f, "simulate:\n  robots: three\n");
  EXPECT_EQ(ErrorOf([&] { LoadSimulateOptions(f); }),
            f.string() + ":2: simulate.robots: expected a whole number, got 'three'");
  test::WriteText(f, "simulaet:\n  robots: 3\n");
  EXPECT_NE(ErrorOf([&] { LoadSimulateOptions(f); }).find(":1: unknown section 'simulaet'"), std::string::npos);
  test::WriteText(f, "simulate:\n  drop_fraction: 2\n");
  EXPECT_NE(ErrorOf([&] { LoadSimulateOptions(f); }).find("drop_fraction must be in [0, 1]"), std::string::npos);
  test::WriteText(f, "simulate: [1, 2\n");
  EXPECT_NE(ErrorOf([&] { LoadSimulateOptions(f); }).find("YAML syntax error"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadSimulateOptions(tmp / "none.yaml"); }).find("config file not found"),
            std::string::npos);
  test::WriteText(f, "dr:\n  eps: 1\n");
  EXPECT_NE(ErrorOf([&] { MakeEstimator("dr", f); }).find(":2: unknown key 'eps' in section 'dr' (known: epsilon, "),
            std::string::npos);
}

TEST(Config, EstimatorSectionsSetOptionsAndReportThem) {
  test::TempDir tmp;
  const auto f = tmp / "c.yaml";
  // The example, plus an rpgo section: each estimator reads only its own section.
  test::WriteText(f, "drpgo:\n  epsilon: 1e-10\n  max_iterations: 100000\nrpgo:\n  solver: gradient_descent\n  beta: 0.7\n");
  const ConfiguredEstimator d = MakeEstimator("drpgo", f);
  EXPECT_EQ(d.estimator->Name(), "drpgo");
  EXPECT_NE(d.options_yaml.find("  epsilon: 1e-10\n"), std::string::npos) << d.options_yaml;
  EXPECT_NE(d.options_yaml.find("  max_iterations: 100000\n"), std::string::npos);
  EXPECT_NE(d.options_yaml.find("  sigma: 0.3\n"), std::string::npos);  // default in effect
  const ConfiguredEstimator r = MakeEstimator("rpgo", f);
  EXPECT_NE(r.options_yaml.find("  solver: gradient_descent\n"), std::string::npos) << r.options_yaml;
  EXPECT_NE(r.options_yaml.find("  beta: 0.7\n"), std::string::npos);
  test::WriteText(f, "rpgo:\n  solver: newton\n");
  EXPECT_NE(ErrorOf([&] { MakeEstimator("rpgo", f); }).find("rpgo: solver must be levenberg_marquardt or gradient_descent"),
            std::string::npos);
  test::WriteText(f, "drpgo:\n  beta: 1.5\n");
  EXPECT_NE(ErrorOf([&] { MakeEstimator("drpgo", f); }).find("beta must be in (0, 1)"), std::string::npos);
}

TEST(Config, EstimatorRegistry) {
  ASSERT_EQ(KnownEstimators().size(), 3u);
  EXPECT_EQ(KnownEstimators()[0].name, "dr");
  const ConfiguredEstimator c = MakeEstimator("dr", std::nullopt);
  EXPECT_EQ(c.estimator->Name(), "dr");
  EXPECT_EQ(c.options_yaml.rfind("dr:\n  epsilon: 1e-09\n", 0), 0u) << c.options_yaml;
  EXPECT_THROW(MakeEstimator("nope", std::nullopt), UsageError);
}

TEST(Config, ShippedConfigsLoad) {
  // Every shipped config parses and validates.
  for (const auto& e : std::filesystem::recursive_directory_iterator(
           std::filesystem::path(MRLOC_SOURCE_DIR) / "configs")) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_EQ(ErrorOf([&] { LoadSimulateOptions(e.path()); }), "") << e.path();
    EXPECT_EQ(ErrorOf([&] {
                LoadStudyOptions(e.path()).Validate();
                for (const char* est : {"dr", "rpgo", "drpgo"}) MakeEstimator(est, e.path());
              }),
              "")
        << e.path();
  }
}

}  // namespace
}  // namespace mrloc
