// Helpers shared by the tests: temporary directories, files, running the mrloc binary.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"
#include "estimate/graph/measurement_set.h"

namespace mrloc {
// Readable gtest output for the plain-data types.
inline void PrintTo(const PoseId& id, std::ostream* os) { *os << "(robot " << id.robot << ", k " << id.k << ")"; }
inline void PrintTo(MeasurementType t, std::ostream* os) { *os << ToString(t); }
}  // namespace mrloc

namespace mrloc::test {

namespace fs = std::filesystem;

// A fresh directory under the system temp dir, removed with its contents on destruction.
class TempDir {
 public:
  TempDir() {
    std::string templ = (fs::temp_directory_path() / "mrloc_test_XXXXXX").string();
    path_ = ::mkdtemp(templ.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

inline std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline fs::path TestData(const std::string& rel) { return fs::path(MRLOC_TEST_DATA) / rel; }

// Copies the measurement set tests/data/<name> into a new directory `dst`.
inline void CopyDir(const fs::path& src, const fs::path& dst) {
  fs::create_directories(dst);
  fs::copy(src, dst, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
}

#ifdef MRLOC_BINARY  // the CLI tests of tests/pipeline only
struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs the shell command `cmd` and captures its output.
inline CliResult RunCommand(const std::string& cmd) {
  TempDir tmp;
  const std::string full = cmd + " >'" + (tmp / "out").string() + "' 2>'" + (tmp / "err").string() + "' </dev/null";
  const int status = std::system(full.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadText(tmp / "out");
  r.err = ReadText(tmp / "err");
  return r;
}

// Runs `mrloc ARGS` (ARGS is shell-quoted by the caller) and captures its output.
inline CliResult RunMrloc(const std::string& args) { return RunCommand(std::string("'") + MRLOC_BINARY + "' " + args); }

#endif  // MRLOC_BINARY

inline std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }

// A pose as the cells of g2o's VERTEX_SE3:QUAT and EDGE_SE3:QUAT: " x y z qx qy qz qw".
inline std::string G2oPoseCells(const SE3& T) {
  const Eigen::Quaterniond q = T.rotation().ToQuaternion();
  std::string s;
  for (const double v : {T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w()})
    s += " " + FormatDouble(v);
  return s;
}

// The message of the InputError or UsageError f throws; "" if it throws none.
inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace mrloc::test
