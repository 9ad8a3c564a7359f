// Interruption through the real binary (docs/formats.md §0, "Interruption"): `simulate`, `batch`,
// `reproduce` and `process`, killed with SIGKILL at random points several times and then run
// again, write exactly the bytes of an uninterrupted run, with no run lost or done twice and no
// temporary left; SIGINT stops at once with one line and status 130; a changed input reruns
// exactly what depends on it, and the outputs equal a fresh run's.
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "common/test_util.h"
#include "estimate/common/temporary.h"

extern char** environ;

namespace mrloc {
namespace {

namespace fs = std::filesystem;
using test::ReadText;
using test::TempDir;
using test::WriteText;

// Starts `mrloc args` with stdout and stderr to `log`, and `env` ("NAME=VALUE") added to the
// environment.
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log, std::vector<std::string> env = {}) {
  std::vector<std::string> argv_s = {MRLOC_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> envp;
  for (char** e = environ; *e; ++e) envp.push_back(*e);
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, MRLOC_BINARY, &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0) << "cannot start " << MRLOC_BINARY;
  return pid;
}

int WaitFor(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// Runs to the end; returns the wall time in seconds.
double RunToEnd(const std::vector<std::string>& args, const fs::path& log) {
  const auto t0 = std::chrono::steady_clock::now();
  const int status = WaitFor(Spawn(args, log));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "mrloc failed:\n" << ReadText(log);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Every file under `dir`: relative path → bytes, with `dir` itself written as OUT.
std::map<std::string, std::string> Tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::string text = ReadText(e.path());
    for (std::size_t at; (at = text.find(dir.string())) != std::string::npos;) text.replace(at, dir.string().size(), "OUT");
    files[fs::relative(e.path(), dir).string()] = text;
  }
  return files;
}

std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (IsTemporaryName(e.path())) found.push_back(e.path().string());
  return found;
}

// What differs by design between one invocation and another: batch.yaml's counts of runs done and
// already done, the wall times of OUT.summary.yaml, and report.md's "(cached)" marks.
std::string WithoutAccounting(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("runs_done: ", 0) == 0 || line.rfind("runs_skipped_as_already_done: ", 0) == 0 ||
        line.rfind("wall_time_s: ", 0) == 0)
      continue;
    if (line.size() > 9 && line.compare(line.size() - 9, 9, " (cached)") == 0) line.resize(line.size() - 9);
    out += line + "\n";
  }
  return out;
}

long CountOf(const std::string& batch_yaml, const std::string& key) {
  const std::size_t at = batch_yaml.find(key + ": ");
  return at == std::string::npos ? -1 : std::stol(batch_yaml.substr(at + key.size() + 2));
}

void ExpectSameTrees(const fs::path& ref, const fs::path& out) {
  auto a = Tree(ref), b = Tree(out);
  for (auto* t : {&a, &b})
    for (auto& [name, text] : *t)
      if (fs::path(name).extension() == ".yaml" || fs::path(name).extension() == ".md") text = WithoutAccounting(text);
  std::vector<std::string> names_a, names_b;
  for (const auto& [n, _] : a) names_a.push_back(n);
  for (const auto& [n, _] : b) names_b.push_back(n);
  ASSERT_EQ(names_a, names_b);
  for (const auto& [name, text] : a) EXPECT_TRUE(text == b[name]) << name << " differs";
}

// The scenario of each command: its arguments with OUT in place of the output directory.
struct Scenario {
  std::string name;
  std::vector<std::string> args;
  std::string marker = "";  // SIGINT comes when OUT/marker appears (else a third of the run later)
};

std::vector<std::string> WithOut(std::vector<std::string> args, const fs::path& out) {
  for (std::string& a : args)
    if (a == "OUT") a = out.string();
  return args;
}

// The trials of the batch scenarios.
constexpr int kTrials = 5;

// Inputs shared by the scenarios: a simulate config and kTrials trials of it, simulated on first
// use (Simulated()), not when the scenarios are listed: every process of this binary lists them.
struct Inputs {
  TempDir dir;
  fs::path config = dir / "study.yaml";
  fs::path trials = dir / "sim";
  bool simulated = false;
  Inputs() {
    WriteText(config, R"(study:
  title: "interruption"
  trials: 3
  seed: 3
  sweep: robots
  values: [2, 3]
  estimators: [dr, drpgo, rpgo]
  variants: [pose, bearing]
  robot: 1
  table_steps: [0, 40]
  metrics: [rms]
  bootstrap: 20
simulate:
  steps: 40
  robots: 3
  path: zigzag
drpgo:
  epsilon: 1e-8
)");
  }
  void Simulate() {
    if (simulated) return;
    simulated = true;
    const int status = WaitFor(Spawn({"simulate", "--config", config.string(), "--trials", std::to_string(kTrials), "--out",
                                      trials.string()},
                                     dir / "sim.log"));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadText(dir / "sim.log");
  }
  std::vector<std::string> TrialArgs() const {
    std::vector<std::string> a;
    for (int t = 0; t < kTrials; ++t) a.push_back((trials / ("trial_000" + std::to_string(t))).string());
    return a;
  }
};

Inputs& Shared() {
  static Inputs in;  // its directory is removed at exit
  return in;
}
const Inputs& Simulated() {
  Shared().Simulate();
  return Shared();
}

std::vector<Scenario> Scenarios() {
  const Inputs& in = Shared();
  std::vector<std::string> batch = {"batch"};
  for (const auto& t : in.TrialArgs()) batch.push_back(t);
  for (const char* a : {"--out", "OUT", "--jobs", "2", "--estimators", "dr", "drpgo", "rpgo", "--variants", "pose",
                        "bearing", "--config", in.config.c_str(), "--bootstrap", "20"})
    batch.push_back(a);
  return {
      {"simulate", {"simulate", "--config", in.config.string(), "--trials", "100", "--out", "OUT"}, "trial_0005"},
      {"batch", batch},
      {"reproduce", {"reproduce", in.config.string(), "--out", "OUT", "--jobs", "2"}},
      {"process", {"process", (fs::path(MRLOC_SOURCE_DIR) / "datasets/sample/run").string(), "--out", "OUT",
                   "--jobs", "2"}},
  };
}

class Interrupted : public ::testing::TestWithParam<int> {};

// Killed with SIGKILL 3 times, at uniform random times over an uninterrupted run's length, then run
// to the end: the bytes of an uninterrupted run, no temporary left, every run done once.
TEST_P(Interrupted, SigkillAtRandomPointsThenRerunWritesTheUninterruptedBytes) {
  Simulated();
  const Scenario s = Scenarios()[GetParam()];
  TempDir tmp;
  const double seconds = RunToEnd(WithOut(s.args, tmp / "ref"), tmp / "ref.log");
  std::mt19937 rng(static_cast<unsigned>(17 + GetParam()));
  std::uniform_real_distribution<double> when(0.0, seconds);
  for (int kill = 0; kill < 3; ++kill) {
    const pid_t pid = Spawn(WithOut(s.args, tmp / "out"), tmp / "killed.log");
    std::this_thread::sleep_for(std::chrono::duration<double>(when(rng)));
    ::kill(pid, SIGKILL);
    WaitFor(pid);
  }
  RunToEnd(WithOut(s.args, tmp / "out"), tmp / "out.log");
  EXPECT_EQ(Temporaries(tmp / "out"), std::vector<std::string>{});
  ExpectSameTrees(tmp / "ref", tmp / "out");
  if (s.name == "batch") {  // every run counted once over the last invocation: done or already done
    const std::string y = ReadText(tmp / "out/batch.yaml");
    EXPECT_EQ(CountOf(y, "runs_done") + CountOf(y, "runs_skipped_as_already_done"), kTrials * 2 * 3) << y;
  }
}

// Killed in the middle of an atomic write (MRLOC_KILL_AT_WRITE, estimate/common/temporary.h: half
// the bytes written, then SIGKILL), at a random one of the first 60 writes, 4 times, then run to
// the end: the same as above. This is the test that fails when writes are not atomic: the killed
// write's half file is then taken as done.
TEST_P(Interrupted, SigkillInTheMiddleOfAWriteThenRerunWritesTheUninterruptedBytes) {
  Simulated();
  const Scenario s = Scenarios()[GetParam()];
  TempDir tmp;
  RunToEnd(WithOut(s.args, tmp / "ref"), tmp / "ref.log");
  std::mt19937 rng(static_cast<unsigned>(29 + GetParam()));
  std::uniform_int_distribution<int> write(1, 60);
  int killed = 0;
  for (int kill = 0; kill < 4; ++kill) {
    const int status = WaitFor(Spawn(WithOut(s.args, tmp / "out"), tmp / "killed.log",
                                     {"MRLOC_KILL_AT_WRITE=" + std::to_string(write(rng))}));
    killed += WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  }
  EXPECT_GE(killed, 1) << "no write was interrupted";
  RunToEnd(WithOut(s.args, tmp / "out"), tmp / "out.log");
  EXPECT_EQ(Temporaries(tmp / "out"), std::vector<std::string>{});
  ExpectSameTrees(tmp / "ref", tmp / "out");
}

// Ctrl-C: status 130, one line naming the interrupt, no temporary; the rerun completes the output.
TEST_P(Interrupted, SigintStopsWithOneLineAndStatus130) {
  Simulated();
  const Scenario s = Scenarios()[GetParam()];
  TempDir tmp;
  const double seconds = RunToEnd(WithOut(s.args, tmp / "ref"), tmp / "ref.log");
  // The signal comes once main() runs (OUT/marker appears), and a third of a run later unless the
  // scenario has a marker: before main, while the shared libraries load, a signal has its default
  // action and nothing has been written. A run that ends first is run again with the signal
  // sooner, up to 4 times.
  int status = 0;
  std::string log;
  double delay = s.marker.empty() ? seconds / 3 : 0;
  for (int attempt = 0; attempt < 4; ++attempt, delay /= 4) {
    fs::remove_all(tmp / "out");
    const pid_t pid = Spawn(WithOut(s.args, tmp / "out"), tmp / "int.log");
    const fs::path marker = tmp / "out" / s.marker;
    for (int i = 0; i < 5000 && !fs::exists(marker); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(pid, SIGINT);
    status = WaitFor(pid);
    log = ReadText(tmp / "int.log");
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) break;
  }
  ASSERT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "every run finished before the signal came";
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << log;
  std::string last = log.substr(0, log.find_last_not_of('\n') + 1);
  last = last.substr(last.find_last_of('\n') + 1);
  EXPECT_EQ(last.rfind("mrloc: interrupted (SIGINT)", 0), 0u) << log;
  EXPECT_EQ(log.find("mrloc: interrupted"), log.rfind("mrloc: interrupted")) << "one line, once:\n" << log;
  EXPECT_EQ(Temporaries(tmp / "out"), std::vector<std::string>{});
  RunToEnd(WithOut(s.args, tmp / "out"), tmp / "out.log");
  ExpectSameTrees(tmp / "ref", tmp / "out");
}

INSTANTIATE_TEST_SUITE_P(Commands, Interrupted, ::testing::Range(0, 4),
                         [](const ::testing::TestParamInfo<int>& i) { return Scenarios()[i.param].name; });

// A changed option reruns exactly the runs of that estimator; a changed trial exactly that trial's
// runs; and each time the outputs equal a fresh batch's.
TEST(ChangedInput, BatchRerunsExactlyWhatDependsOnIt) {
  const Inputs& in = Simulated();
  TempDir tmp;
  const fs::path trials = tmp / "trials";
  test::CopyDir(in.trials, trials);
  auto args = [&](const fs::path& config, const fs::path& out) {
    std::vector<std::string> a = {"batch"};
    for (int t = 0; t < kTrials; ++t) a.push_back((trials / ("trial_000" + std::to_string(t))).string());
    for (const char* x : {"--out", out.c_str(), "--jobs", "2", "--estimators", "dr", "drpgo", "rpgo", "--variants",
                          "pose", "bearing", "--config", config.c_str(), "--bootstrap", "20"})
      a.push_back(x);
    return a;
  };
  RunToEnd(args(in.config, tmp / "out"), tmp / "a.log");
  // One value of drpgo's section: its 2 runs per trial again, and no other.
  const fs::path changed = tmp / "changed.yaml";
  std::string text = ReadText(in.config);
  text.replace(text.find("epsilon: 1e-8"), 13, "epsilon: 1e-6");
  WriteText(changed, text);
  RunToEnd(args(changed, tmp / "out"), tmp / "b.log");
  EXPECT_EQ(CountOf(ReadText(tmp / "out/batch.yaml"), "runs_done"), kTrials * 2);
  RunToEnd(args(changed, tmp / "fresh1"), tmp / "f1.log");
  ExpectSameTrees(tmp / "fresh1", tmp / "out");
  // One trial's inter-robot rows: its 6 runs again, and no other.
  const fs::path rows = trials / "trial_0003" / "inter_robot.csv";
  std::string csv = ReadText(rows);
  WriteText(rows, csv.substr(0, csv.find('\n', csv.size() / 2) + 1));
  RunToEnd(args(changed, tmp / "out"), tmp / "c.log");
  EXPECT_EQ(CountOf(ReadText(tmp / "out/batch.yaml"), "runs_done"), 2 * 3);
  RunToEnd(args(changed, tmp / "fresh2"), tmp / "f2.log");
  ExpectSameTrees(tmp / "fresh2", tmp / "out");
}

// A changed simulate value in a study simulates its trials again, and the study's outputs equal a
// fresh study's.
TEST(ChangedInput, ReproduceResimulatesOnAChangedSimulateValue) {
  const Inputs& in = Shared();
  TempDir tmp;
  RunToEnd({"reproduce", in.config.string(), "--out", (tmp / "out").string(), "--jobs", "2"}, tmp / "a.log");
  const fs::path changed = tmp / "study.yaml";
  std::string text = ReadText(in.config);
  text.replace(text.find("steps: 40"), 9, "steps: 30");
  WriteText(changed, text);
  RunToEnd({"reproduce", changed.string(), "--out", (tmp / "out").string(), "--jobs", "2"}, tmp / "b.log");
  RunToEnd({"reproduce", changed.string(), "--out", (tmp / "fresh").string(), "--jobs", "2"}, tmp / "c.log");
  ExpectSameTrees(tmp / "fresh", tmp / "out");
}

// One changed image reruns that robot's detection and what follows it, not the odometry or the
// other robot's detection; the outputs equal a fresh run's.
TEST(ChangedInput, ProcessRerunsTheStagesOfOneChangedImage) {
  TempDir tmp;
  const fs::path run = tmp / "run";
  test::CopyDir(fs::path(MRLOC_SOURCE_DIR) / "datasets/sample/run", run);
  RunToEnd({"process", run.string(), "--out", (tmp / "out").string(), "--jobs", "2"}, tmp / "a.log");
  // Robot 2's third image (images.csv lists 00000, 00001, 00002, 00004, ...), replaced by its fourth.
  fs::copy_file(run / "robots/2/images/00004.jpg", run / "robots/2/images/00002.jpg",
                fs::copy_options::overwrite_existing);
  RunToEnd({"process", run.string(), "--out", (tmp / "out").string(), "--jobs", "2"}, tmp / "b.log");
  const std::string log = ReadText(tmp / "b.log");
  EXPECT_NE(log.find("mrloc process: odometry (cached)"), std::string::npos) << log;
  EXPECT_NE(log.find("mrloc process: detect robot 1 (cached)"), std::string::npos) << log;
  EXPECT_EQ(log.find("mrloc process: detect robot 2 (cached)"), std::string::npos) << log;
  EXPECT_NE(log.find("mrloc process: detect robot 2"), std::string::npos) << log;
  RunToEnd({"process", run.string(), "--out", (tmp / "fresh").string(), "--jobs", "2"}, tmp / "c.log");
  ExpectSameTrees(tmp / "fresh", tmp / "out");
}

}  // namespace
}  // namespace mrloc
