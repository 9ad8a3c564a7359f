// Golden outputs, pinned before the estimator registry and the pipeline split (issue 12): every
// estimator's estimates on tests/data/tiny, on one 3-robot set of every measurement type and on
// the MR.CLAM excerpt with landmarks, and one `mrloc process` run of a small rendered run. They
// must stay byte-identical; a change to them needs an explanation in the commit that makes it.
// MRLOC_UPDATE_GOLDEN=1 rewrites them (tests/data/golden/README.md).
#include <gtest/gtest.h>

#include <cstdlib>

#include "common/test_util.h"
#include "common/tiny_run.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/recorded_run.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;
using test::Q;
using test::ReadText;
using test::RunMrloc;

bool Updating() {
  const char* u = std::getenv("MRLOC_UPDATE_GOLDEN");
  return u && std::string(u) == "1";
}

fs::path Golden(const std::string& rel) { return test::TestData("golden/" + rel); }

// Compares `actual` with golden file `rel`, or writes it when updating.
void ExpectGolden(const fs::path& actual, const std::string& rel) {
  const std::string got = ReadText(actual);
  ASSERT_FALSE(got.empty()) << actual;
  if (Updating()) {
    test::WriteText(Golden(rel), got);
    return;
  }
  ASSERT_TRUE(fs::exists(Golden(rel))) << rel << " missing: run with MRLOC_UPDATE_GOLDEN=1";
  EXPECT_EQ(got, ReadText(Golden(rel))) << "golden output changed: " << rel;
}

struct Case {
  const char* set;       // under tests/data, or golden/sets
  const char* name;      // directory under golden/expected
  bool landmarks;
};

class GoldenEstimates : public ::testing::TestWithParam<Case> {};

TEST_P(GoldenEstimates, EveryEstimatorUnchanged) {
  const Case c = GetParam();
  test::TempDir tmp;
  for (const char* est : {"dr", "rpgo", "drpgo", "epgo", "depgo"}) {
    const fs::path out = tmp / (std::string(est) + ".csv");
    const auto r = RunMrloc("estimate " + Q(test::TestData(c.set)) + " --estimator " + est + " --out " + Q(out) +
                            (c.landmarks ? " --landmarks" : "") + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ExpectGolden(out, std::string("expected/") + c.name + "/" + est + ".csv");
    if (std::string(est) == "drpgo")
      ExpectGolden(tmp / "drpgo.comm.csv", std::string("expected/") + c.name + "/drpgo.comm.csv");
    if (std::string(est) == "depgo") {  // the same messages as drpgo's (Sec. 6.3: the same local graphs)
      EXPECT_EQ(ReadText(tmp / "depgo.comm.csv"), ReadText(tmp / "drpgo.comm.csv")) << c.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sets, GoldenEstimates,
                         ::testing::Values(Case{"tiny", "tiny", false}, Case{"golden/sets/pose", "pose", false},
                                           Case{"golden/sets/orientation", "orientation", false},
                                           Case{"golden/sets/position", "position", false},
                                           Case{"golden/sets/bearing", "bearing", false},
                                           Case{"golden/sets/distance", "distance", false},
                                           Case{"golden/sets/mrclam", "mrclam_landmarks", true}),
                         [](const auto& p) { return std::string(p.param.name); });

// The rendered run of tests/pipeline/test_process.cpp (11 steps, 2 robots, seed 42): every
// stage's output that feeds the estimates, the estimates and the errors.
TEST(GoldenProcess, RenderedRunUnchanged) {
  test::TempDir tmp;
  const RecordedRunOptions o = test::TinyRun();
  SimulateRecordedRun(o, 42, tmp / "run");
  const fs::path out = tmp / "out";
  const auto r = RunMrloc("process " + Q(tmp / "run") + " --out " + Q(out) + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* v : {"pose", "orientation", "position", "bearing", "distance"}) {
    for (const char* f : {"inter_robot.csv", "inter_time.csv", "initial.csv", "truth.csv"})
      ExpectGolden(out / "measurements" / v / f, std::string("process/measurements/") + v + "/" + f);
    for (const char* e : {"drpgo", "rpgo"})
      ExpectGolden(out / "estimates" / (std::string(v) + "_" + e + ".csv"),
                   std::string("process/estimates/") + v + "_" + e + ".csv");
  }
  ExpectGolden(out / "estimates" / "dr.csv", "process/estimates/dr.csv");
  ExpectGolden(out / "errors.csv", "process/errors.csv");
}

// The simulator's draws, pinned: the same seed gives the same set under every compiler. Function
// arguments are evaluated in an unspecified order, so Vec3(n(rng), n(rng), n(rng)) once drew the
// coordinates in opposite orders under gcc and clang (datasets/sim/draw.h). The two configs cover
// the Gaussian and VMF streams, setpoint paths, noisy initial poses and every outlier kind.
TEST(GoldenSimulate, TheSameSetOnEveryCompiler) {
  test::TempDir tmp;
  for (const char* c : {"gaussian", "vmf"}) {
    const fs::path out = tmp / c;
    const auto r = RunMrloc("simulate --config " + Q(Golden(std::string("simulate/") + c + ".yaml")) +
                            " --trials 1 --seed 3 --out " + Q(out) + " -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"truth.csv", "initial.csv", "inter_time.csv", "inter_robot.csv", "outliers.csv"})
      ExpectGolden(out / "trial_0000" / f, std::string("simulate/") + c + "/" + f);
  }
}

// Issue 16 changed solvers' paths, not their minimizers: drpgo (and dr with landmarks) solve
// each G_i(k) by Levenberg–Marquardt instead of Algorithm 1, LM builds each trial point's system
// once, and both LMs (rpgo's, EPGO's) factor systems of up to 60 unknowns densely; then drpgo's
// LM adds the second-order Hessian terms and both LMs solve stars by 6×6 arrow elimination.
// Every estimate pinned before (golden/before_issue16/, the files it rewrote) is
// within 2e-8 m and 2e-8 rad of today's: each solve stops at ‖grad f‖ ≤ 1e-9, from either side
// of the minimizer (measured: at most 8.2e-9 m).
TEST(GoldenChanges, Issue16StaysWithinTheSolverTolerance) {
  const fs::path before = Golden("before_issue16");
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(before)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), before);
    const PoseTable old_table = ReadPoseTable(entry.path()), now = ReadPoseTable(Golden(rel.string()));
    ASSERT_EQ(old_table.size(), now.size()) << rel;
    for (const auto& [id, T] : old_table) {
      ASSERT_TRUE(now.count(id)) << rel;
      const SE3& U = now.at(id);
      EXPECT_LT((T.translation() - U.translation()).norm(), 2e-8) << rel << " k " << id.k << " robot " << id.robot;
      EXPECT_LT(SO3::Distance(T.rotation(), U.rotation()), 2e-8) << rel << " k " << id.k << " robot " << id.robot;
    }
    ++files;
  }
  EXPECT_EQ(files, 35);
}

}  // namespace
}  // namespace mrloc
