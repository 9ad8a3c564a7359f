// `mpirun -np 3 mrloc batch|reproduce` (pipeline/cluster.h, docs/performance.md): the outputs are
// byte for byte those of one process, and so is a resumed run. Built only with MPI
// (MRLOC_HAVE_MPI); CI installs Open MPI (scripts/install-deps.sh).
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "common/test_util.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;
using test::Q;
using test::ReadText;
using test::RunMrloc;
using test::TempDir;

// Every file under dir, by relative path, with its bytes.
std::map<std::string, std::string> Tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = ReadText(e.path());
  return files;
}

void ExpectSameTree(const fs::path& a, const fs::path& b) {
  const auto ta = Tree(a), tb = Tree(b);
  ASSERT_GT(ta.size(), 5u);
  for (const auto& [name, bytes] : ta) {
    ASSERT_TRUE(tb.count(name)) << name << " only in the one-process run";
    EXPECT_EQ(bytes, tb.at(name)) << name << " differs";
  }
  for (const auto& [name, bytes] : tb) EXPECT_TRUE(ta.count(name)) << name << " only in the MPI run";
}

// mpirun as root needs --allow-run-as-root, and more ranks than cores --oversubscribe.
test::CliResult Mpirun(int ranks, const std::string& args) {
  return test::RunCommand(std::string(MRLOC_MPIEXEC) + " --allow-run-as-root --oversubscribe -np " +
                          std::to_string(ranks) + " '" + MRLOC_BINARY + "' " + args);
}

// Four simulated trials under dir/trials (seeds seed..seed+3); returns them as arguments.
std::string WriteTrials(const fs::path& dir, const SimOptions& o, std::uint64_t seed) {
  std::string trials;
  for (int t = 0; t < 4; ++t) {
    const fs::path trial = dir / ("trials/trial_000" + std::to_string(t));
    WriteMeasurementSet(trial, Simulate(o, seed + static_cast<std::uint64_t>(t)));
    trials += " " + Q(trial);
  }
  return trials;
}

TEST(Mpi, BatchOnThreeRanksWritesTheBytesOfOneProcessAndResumes) {
  TempDir tmp;
  SimOptions o;
  o.robots = 3;
  o.steps = 20;
  const std::string trials = WriteTrials(tmp.path(), o, 10);
  const std::string args = "batch" + trials + " --estimators dr,drpgo,rpgo --variants pose,bearing --bootstrap 20 --out ";
  const auto serial = RunMrloc(args + Q(tmp / "out"));
  ASSERT_EQ(serial.exit_code, 0) << serial.err;
  fs::rename(tmp / "out", tmp / "serial");
  const auto mpi = Mpirun(3, args + Q(tmp / "out"));
  ASSERT_EQ(mpi.exit_code, 0) << mpi.err;
  EXPECT_EQ(mpi.out, serial.out);
  ExpectSameTree(tmp / "serial", tmp / "out");
  // Resumed: nothing to do, on one process and on three, and the same bytes again.
  fs::rename(tmp / "out", tmp / "mpi");
  fs::rename(tmp / "serial", tmp / "out");
  ASSERT_EQ(RunMrloc(args + Q(tmp / "out")).exit_code, 0);
  fs::rename(tmp / "out", tmp / "serial");
  fs::rename(tmp / "mpi", tmp / "out");
  const auto again = Mpirun(3, args + Q(tmp / "out"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(ReadText(tmp / "out" / "batch.yaml").find("runs_done: 0\n"), std::string::npos) << ReadText(tmp / "out" / "batch.yaml");
  ExpectSameTree(tmp / "serial", tmp / "out");
  // A bad option stops every rank with exit status 2.
  const auto bad = Mpirun(3, "batch" + trials + " --estimators magic --out " + Q(tmp / "bad"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("magic"), std::string::npos) << bad.err;
}

// A run that fails on some rank is reported as one process reports it: the same failures.csv,
// the other runs done, exit status 1 once everything is written.
TEST(Mpi, AFailedRunIsReportedAsByOneProcess) {
  TempDir tmp;
  SimOptions o;
  o.robots = 2;
  o.steps = 10;
  const std::string trials = WriteTrials(tmp.path(), o, 20);
  { std::ofstream(tmp / "trials/trial_0002/inter_robot.csv", std::ios::app) << "garbage,line\n"; }
  const std::string args = "batch" + trials + " --estimators dr,drpgo --bootstrap 10 --out ";
  const auto serial = RunMrloc(args + Q(tmp / "out"));
  EXPECT_EQ(serial.exit_code, 1) << serial.err;
  fs::rename(tmp / "out", tmp / "serial");
  const auto mpi = Mpirun(3, args + Q(tmp / "out"));
  EXPECT_EQ(mpi.exit_code, 1) << mpi.err;
  EXPECT_NE(ReadText(tmp / "out" / "failures.csv").find("trial_0002"), std::string::npos);
  ExpectSameTree(tmp / "serial", tmp / "out");
  EXPECT_NE(mpi.err.find("trial_0002 as-is/drpgo"), std::string::npos) << mpi.err;  // reported by rank 0
}

TEST(Mpi, ReproduceOnThreeRanksWritesTheBytesOfOneProcess) {
  TempDir tmp;
  const std::string args = "reproduce " + Q(test::TestData("study/tiny.yaml")) + " --out " + Q(tmp / "out");
  const auto serial = RunMrloc(args);
  ASSERT_EQ(serial.exit_code, 0) << serial.err;
  fs::rename(tmp / "out", tmp / "serial");
  const auto mpi = Mpirun(3, args);
  ASSERT_EQ(mpi.exit_code, 0) << mpi.err;
  ExpectSameTree(tmp / "serial", tmp / "out");
}

}  // namespace
}  // namespace mrloc
