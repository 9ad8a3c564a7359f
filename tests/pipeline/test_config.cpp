// Config files: every key validated in one place, errors with FILE:LINE, values in effect.
#include <gtest/gtest.h>

#include "common/sim_set.h"
#include "common/test_util.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "datasets/io/csv.h"
#include "datasets/sim/recorded_run.h"
#include "pipeline/config.h"

namespace mrloc {
namespace {

using test::ErrorOf;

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
            "neighbour_seed, both_directions, measurement_every, type, rotation_noise, odom_rot_sigma, meas_rot_sigma, "
            "odom_kappa, meas_kappa, odom_trans_sigma, meas_trans_sigma, distance_sigma, "
            "odom_speed_fraction, odom_yaw_rate_sigma, distance_fraction, with_distance, "
            "initial_rot_sigma, initial_trans_sigma, outlier_fraction, outlier_kind)");
  test::WriteText(f, "simulate:\n  path: spiral\n");
  EXPECT_EQ(ErrorOf([&] { LoadSimulateOptions(f); }),
            f.string() + ":2: simulate.path: expected loops, zigzag, setpoint, parallel or sinusoid, got 'spiral'");
  test::WriteText(f, "simulate:\n  type: velocity\n  rotation_noise: vmf\n");
  EXPECT_NE(ErrorOf([&] { LoadSimulateOptions(f); }).find(":2: simulate.type: expected pose, orientation, position, bearing or distance, got 'velocity'"),
            std::string::npos);
  test::WriteText(f, "simulate:\n  rotation_noise: cauchy\n");
  EXPECT_NE(ErrorOf([&] { LoadSimulateOptions(f); }).find("expected gaussian or vmf, got 'cauchy'"), std::string::npos);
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

// Numbers that must never pass (issue: hardening): NaN and ±inf in any number of any section, and
// keys that are not names, are FILE:LINE errors, whatever the option's own check would say.
TEST(Config, RejectsNonFiniteNumbersAndKeysThatAreNotNames) {
  test::TempDir tmp;
  const auto f = tmp / "c.yaml";
  for (const char* v : {".nan", ".NaN", ".inf", "-.inf", "+.Inf"}) {
    test::WriteText(f, std::string("simulate:\n  robots: 3\n  speed: ") + v + "\n");
    EXPECT_EQ(ErrorOf([&] { LoadSimulateOptions(f); }),
              f.string() + ":3: simulate.speed: must be a finite number, not '" + v + "'");
    test::WriteText(f, std::string("drpgo:\n  epsilon: ") + v + "\n");
    EXPECT_EQ(ErrorOf([&] { MakeEstimator("drpgo", f); }),
              f.string() + ":2: drpgo.epsilon: must be a finite number, not '" + v + "'");
  }
  test::WriteText(f, "study:\n  trials: 2\n  estimators: [dr]\n  variants: [pose]\n  bootstrap: 1\n? [a, b]\n: 1\n");
  EXPECT_NE(ErrorOf([&] { LoadStudyOptions(f); }).find(":6: a key must be a plain name, not a list or a map"),
            std::string::npos);
  test::WriteText(f, "simulate:\n  ? {x: 1}\n  : 2\n");
  EXPECT_NE(ErrorOf([&] { LoadSimulateOptions(f); }).find(":2: a key must be a plain name"), std::string::npos);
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
  EXPECT_EQ(ErrorOf([&] { MakeEstimator("rpgo", f); }),
            f.string() + ":2: rpgo.solver: expected levenberg_marquardt, gradient_descent, incremental or certified, got 'newton'");
  test::WriteText(f, "drpgo:\n  beta: 1.5\n");
  EXPECT_NE(ErrorOf([&] { MakeEstimator("drpgo", f); }).find("beta must be in (0, 1)"), std::string::npos);
}

TEST(Config, EstimatorRegistry) {
  ASSERT_EQ(Estimators().size(), 14u);
  EXPECT_EQ(Estimators()[0].name, "dr");
  EXPECT_FALSE(GetEstimator("dr").traits.uses_inter_robot);
  EXPECT_TRUE(GetEstimator("drpgo").traits.distributed);
  EXPECT_FALSE(GetEstimator("rpgo").traits.distributed);
  EXPECT_TRUE(GetEstimator("depgo").traits.distributed);
  EXPECT_FALSE(GetEstimator("epgo").traits.distributed);
  EXPECT_TRUE(GetEstimator("dmap").traits.distributed);
  EXPECT_TRUE(GetEstimator("ci-ekf").traits.distributed);
  EXPECT_TRUE(GetEstimator("ci-ekf").traits.gives_covariance);
  EXPECT_TRUE(GetEstimator("dmap-approx").traits.gives_smoothed);
  EXPECT_TRUE(GetEstimator("ekf").traits.gives_covariance);
  for (const EstimatorEntry& e : Estimators()) {
    const ConfiguredEstimator m = MakeEstimator(std::string(e.name), std::nullopt);
    EXPECT_EQ(m.estimator->Name(), e.name);  // the class's kName is the registered name
    EXPECT_EQ(DescribeTraits(m.estimator->Traits()), DescribeTraits(e.traits));
  }
  EXPECT_EQ(InRegistryOrder({"rpgo", "x", "dr"}), (std::vector<std::string>{"dr", "rpgo", "x"}));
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
                for (const EstimatorEntry& est : Estimators()) MakeEstimator(std::string(est.name), e.path());
                // and a study's labelled configurations (NAME@LABEL) with their sections
                for (const std::string& name : LoadStudyOptions(e.path()).estimators) MakeEstimator(name, e.path());
              }),
              "")
        << e.path();
  }
}

// Sets every visited field to a valid value other than its default, writes it as YAML, and
// records where each field lives, to check that the fields visited cover the whole struct.
class Perturber final : public FieldVisitor {
 public:
  void Visited(const char* key, const void* field, std::size_t size) override {
    ranges_.push_back({reinterpret_cast<std::uintptr_t>(field), size, key});
  }
  void Field(const char* key, double& v) override { v = 0.9 * v + 0.01; Put(key, FormatDouble(v)); }
  void Field(const char* key, int& v) override { Put(key, std::to_string(++v)); }
  void Field(const char* key, std::int64_t& v) override { Put(key, std::to_string(++v)); }
  void Field(const char* key, bool& v) override { v = !v; Put(key, v ? "true" : "false"); }
  void Field(const char* key, std::string& v) override { v += "x"; Put(key, v); }
  void Field(const char* key, std::vector<std::string>& v) override { v.push_back("x"); Put(key, "[...]"); }
  void Field(const char* key, std::vector<int>& v) override { v.push_back(1); Put(key, "[...]"); }
  // Not "incremental": it refuses pcm and robust losses, which are perturbed too (epgo's solver
  // then stays levenberg_marquardt; test_incremental_chain.cpp runs it, test_cli.cpp its keys).
  void Choice(const char* key, int* index, std::span<const std::string_view> names) override {
    const int n = static_cast<int>(names.size());
    *index = (*index + 1) % n;
    if (names[*index] == "incremental") *index = (*index + 1) % n;
    Put(key, std::string(names[*index]));
  }
  // "key: value" per field, in order.
  const std::vector<std::pair<std::string, std::string>>& values() const { return values_; }

  // Every byte of [base, base + size) is a visited field or padding before an aligned field.
  void ExpectCovers(const void* base, std::size_t size, const std::string& what) const {
    auto r = ranges_;
    std::sort(r.begin(), r.end(), [](const auto& a, const auto& b) { return a.begin < b.begin; });
    std::uintptr_t at = reinterpret_cast<std::uintptr_t>(base);
    for (const auto& f : r) {
      ASSERT_GE(f.begin, at) << what << ": field " << f.key << " overlaps another or is outside";
      EXPECT_LT(f.begin - at, std::min<std::size_t>(f.size, 8))
          << what << ": " << (f.begin - at) << " bytes before '" << f.key << "' are no visited field";
      at = f.begin + f.size;
    }
    EXPECT_LT(reinterpret_cast<std::uintptr_t>(base) + size - at, 8u)
        << what << ": the last " << (reinterpret_cast<std::uintptr_t>(base) + size - at)
        << " bytes are no visited field";
  }

 private:
  struct Range {
    std::uintptr_t begin;
    std::size_t size;
    std::string key;
  };
  void Put(const char* key, const std::string& value) { values_.emplace_back(key, value); }
  std::vector<Range> ranges_;
  std::vector<std::pair<std::string, std::string>> values_;
};

// Every estimator field can be set from YAML and is reported in summary.yaml; a field missing
// from an options struct's VisitFields fails the coverage check.
TEST(Config, EveryEstimatorFieldRoundTripsThroughSummaryYaml) {
  test::TempDir tmp;
  // A set with covariances on every row, so that any weighting can run.
  test::WriteSimulatedSet(tmp / "set", 3, 5, 1);
  for (const EstimatorEntry& e : Estimators()) {
    const std::string name(e.name);
    auto options = e.default_options();
    Perturber p;
    options->VisitFields(p);
    const auto [data, size] = options->Storage();
    p.ExpectCovers(data, size, name + " options");
    ASSERT_FALSE(p.values().empty()) << name;
    std::string yaml = name + ":\n";
    for (const auto& [k, v] : p.values()) yaml += "  " + k + ": " + v + "\n";
    test::WriteText(tmp / (name + ".yaml"), yaml);
    const auto r = test::RunMrloc("estimate " + test::Q(tmp / "set") + " --estimator " + name +
                                  " --out " + test::Q(tmp / (name + ".csv")) + " --config " +
                                  test::Q(tmp / (name + ".yaml")) + " -q");
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err << "\n" << yaml;
    const std::string summary = test::ReadText(tmp / (name + ".summary.yaml"));
    for (const auto& [k, v] : p.values())
      EXPECT_NE(summary.find("    " + k + ": " + v + "\n"), std::string::npos) << name << "." << k << "\n" << summary;
  }
}

TEST(Config, SimulateStudyAndRecordedRunFieldsCoverTheirStructs) {
  {
    SimOptions o;
    Perturber p;
    o.VisitFields(p);
    p.ExpectCovers(&o, sizeof o, "simulate");
  }
  {
    StudyOptions o;
    Perturber p;
    o.VisitFields(p);
    p.ExpectCovers(&o, sizeof o, "study");
  }
  {
    RecordedRunOptions o;
    Perturber p;
    o.VisitFields(p);
    p.ExpectCovers(&o, sizeof o, "recorded_run");
  }
}

}  // namespace
}  // namespace mrloc
