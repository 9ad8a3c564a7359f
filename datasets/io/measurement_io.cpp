#include "datasets/io/measurement_io.h"

#include <unistd.h>

#include <cmath>
#include <set>
#include <sstream>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"

namespace mrloc {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kPoseHeader[] = {"k", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr std::string_view kInitialHeader[] = {"robot", "x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr std::string_view kInterTimeHeader[] = {"k", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"};
constexpr std::string_view kInterRobotHeader[] = {"k",  "observer", "target", "type",
                                                  "x",  "y",        "z",      "qw",
                                                  "qx", "qy",       "qz",     "d"};

template <std::size_t N>
std::vector<std::string_view> Header(const std::string_view (&names)[N]) {
  return {names, names + N};
}

Vec3 ReadVec3(const CsvReader& r, std::size_t col) {
  return {r.Double(col), r.Double(col + 1), r.Double(col + 2)};
}

SO3 ReadQuaternion(const CsvReader& r, std::size_t col) {
  const Eigen::Quaterniond q(r.Double(col), r.Double(col + 1), r.Double(col + 2), r.Double(col + 3));
  const double n = q.norm();
  if (!(std::abs(n - 1) <= kUnitNormTolerance)) {
    std::ostringstream os;
    os.precision(17);
    os << "quaternion (qw,qx,qy,qz) has norm " << n << ", not 1 (tolerance "
       << kUnitNormTolerance << ")";
    r.Fail(os.str());
  }
  return SO3::FromQuaternion(q);
}

SE3 ReadPose(const CsvReader& r, std::size_t col) {
  const Vec3 t = ReadVec3(r, col);
  return SE3(ReadQuaternion(r, col + 3), t);
}

int ReadRobot(const CsvReader& r, std::size_t col, const std::map<int, SE3>* initial) {
  const int robot = r.Int(col);
  if (robot < 1) r.Fail("robot id " + std::to_string(robot) + " must be >= 1");
  if (initial && !initial->count(robot)) {
    r.Fail("robot " + std::to_string(robot) + " does not appear in initial.csv");
  }
  return robot;
}

// Step order: k never decreases from one row to the next.
void CheckStepOrder(const CsvReader& r, int k, int prev_k, int min_k) {
  if (k < min_k) r.Fail("step k = " + std::to_string(k) + " must be >= " + std::to_string(min_k));
  if (k < prev_k) {
    r.Fail("step k = " + std::to_string(k) + " after k = " + std::to_string(prev_k) +
           ": rows must be in non-decreasing k");
  }
}

void AppendPose(CsvLineWriter& w, const SE3& T) {
  const Vec3& t = T.translation();
  const Eigen::Quaterniond q = T.rotation().ToQuaternion();
  w.Double(t.x()).Double(t.y()).Double(t.z()).Double(q.w()).Double(q.x()).Double(q.y()).Double(q.z());
}

std::map<int, SE3> ReadInitial(const fs::path& path) {
  CsvReader r(path, Header(kInitialHeader));
  std::map<int, SE3> initial;
  while (r.Next()) {
    const int robot = ReadRobot(r, 0, nullptr);
    const SE3 T = ReadPose(r, 1);
    if (!initial.emplace(robot, T).second) r.Fail("duplicate robot " + std::to_string(robot));
  }
  if (initial.empty()) throw InputError(path, 0, "no robots: at least one row is needed");
  return initial;
}

std::vector<InterTimeRow> ReadInterTime(const fs::path& path, const std::map<int, SE3>& initial) {
  CsvReader r(path, Header(kInterTimeHeader));
  std::vector<InterTimeRow> rows;
  std::set<int> seen;  // robots seen at step `k`
  int k_prev = 1;
  // Every robot has exactly one row for every step 1..K.
  auto close_step = [&](int k, long line) {
    if (seen.size() == initial.size()) return;
    for (const auto& [robot, pose] : initial) {
      if (!seen.count(robot)) {
        throw InputError(path, line,
                         "robot " + std::to_string(robot) + " has no row for k = " +
                             std::to_string(k) + " (every robot needs one row per step 1..K)");
      }
    }
  };
  while (r.Next()) {
    const int k = r.Int(0);
    CheckStepOrder(r, k, rows.empty() ? 1 : k_prev, 1);
    if (rows.empty() && k != 1) close_step(1, r.line());
    if (!rows.empty() && k != k_prev) {
      close_step(k_prev, r.line());
      seen.clear();
      if (k != k_prev + 1) close_step(k_prev + 1, r.line());  // a whole step is missing
    }
    const int robot = ReadRobot(r, 1, &initial);
    if (!seen.insert(robot).second) {
      r.Fail("duplicate row for robot " + std::to_string(robot) + " at k = " + std::to_string(k));
    }
    rows.push_back({k, robot, ReadPose(r, 2), r.line()});
    k_prev = k;
  }
  if (!rows.empty()) close_step(k_prev, 0);
  return rows;
}

std::vector<InterRobotRow> ReadInterRobot(const fs::path& path, const std::map<int, SE3>& initial,
                                          int last_inter_time_step) {
  CsvReader r(path, Header(kInterRobotHeader));
  std::vector<InterRobotRow> rows;
  // Cells used by each type: x,y,z = 4..6, quaternion = 7..10, d = 11.
  auto require_empty = [&](std::string_view type, std::initializer_list<std::size_t> cols) {
    for (std::size_t c : cols) {
      if (!r.Empty(c)) {
        r.Fail("cell '" + std::string(kInterRobotHeader[c]) + "' must be empty for type " +
               std::string(type));
      }
    }
  };
  while (r.Next()) {
    InterRobotRow row;
    row.k = r.Int(0);
    CheckStepOrder(r, row.k, rows.empty() ? 0 : rows.back().k, 0);
    if (row.k > last_inter_time_step) {
      r.Fail("step k = " + std::to_string(row.k) + " is after the last inter-time step " +
             std::to_string(last_inter_time_step));
    }
    row.observer = ReadRobot(r, 1, &initial);
    row.target = ReadRobot(r, 2, &initial);
    if (row.observer == row.target) r.Fail("observer and target are both robot " + std::to_string(row.target));
    const std::string_view type_name = r.Str(3);
    const auto type = ParseMeasurementType(type_name);
    if (!type) {
      r.Fail("unknown type '" + std::string(type_name) +
             "' (known: pose, orientation, position, bearing, distance)");
    }
    switch (*type) {
      case MeasurementType::kPose:
        require_empty(type_name, {11});
        row.z = PoseMeasurement{ReadPose(r, 4)};
        break;
      case MeasurementType::kOrientation:
        require_empty(type_name, {4, 5, 6, 11});
        row.z = OrientationMeasurement{ReadQuaternion(r, 7)};
        break;
      case MeasurementType::kPosition:
        require_empty(type_name, {7, 8, 9, 10, 11});
        row.z = PositionMeasurement{ReadVec3(r, 4)};
        break;
      case MeasurementType::kBearing: {
        require_empty(type_name, {7, 8, 9, 10, 11});
        const Vec3 tau = ReadVec3(r, 4);
        const double n = tau.norm();
        if (!(std::abs(n - 1) <= kUnitNormTolerance)) {
          std::ostringstream os;
          os.precision(17);
          os << "bearing (x,y,z) has norm " << n << ", not 1 (tolerance " << kUnitNormTolerance << ")";
          r.Fail(os.str());
        }
        row.z = BearingMeasurement{tau / n};
        break;
      }
      case MeasurementType::kDistance: {
        require_empty(type_name, {4, 5, 6, 7, 8, 9, 10});
        const double d = r.Double(11);
        if (d < 0) r.Fail("distance d = " + std::string(r.Str(11)) + " is negative");
        row.z = DistanceMeasurement{d};
        break;
      }
    }
    row.source_line = r.line();
    rows.push_back(std::move(row));
  }
  return rows;
}

PoseTable ReadPoses(const fs::path& path, const std::map<int, SE3>* initial) {
  CsvReader r(path, Header(kPoseHeader));
  PoseTable poses;
  int k_prev = 0;
  while (r.Next()) {
    const int k = r.Int(0);
    CheckStepOrder(r, k, k_prev, 0);
    const int robot = ReadRobot(r, 1, initial);
    if (!poses.emplace(PoseId{robot, k}, ReadPose(r, 2)).second) {
      r.Fail("duplicate row for robot " + std::to_string(robot) + " at k = " + std::to_string(k));
    }
    k_prev = k;
  }
  return poses;
}

}  // namespace

PoseTable ReadPoseTable(const fs::path& path) { return ReadPoses(path, nullptr); }

MeasurementSet ReadMeasurementSet(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError(dir, 0, "measurement set directory not found");
  if (!fs::is_directory(dir, ec)) throw InputError(dir, 0, "not a directory");
  MeasurementSet set;
  set.source = dir;
  set.initial = ReadInitial(dir / "initial.csv");
  set.inter_time = ReadInterTime(dir / "inter_time.csv", set.initial);
  const int K = set.inter_time.empty() ? 0 : set.inter_time.back().k;
  set.inter_robot = ReadInterRobot(dir / "inter_robot.csv", set.initial, K);
  if (fs::exists(dir / "truth.csv", ec)) set.truth = ReadPoses(dir / "truth.csv", &set.initial);
  if (fs::exists(dir / "meta.yaml", ec)) set.meta_yaml = ReadFileToString(dir / "meta.yaml");
  return set;
}

std::string FormatPoseTable(const PoseTable& poses) {
  std::string out = CsvHeaderLine(Header(kPoseHeader));
  out.reserve(poses.size() * 120);
  CsvLineWriter w(&out);
  for (const auto& [id, T] : poses) {
    w.Int(id.k).Int(id.robot);
    AppendPose(w, T);
    w.End();
  }
  return out;
}

void WritePoseTable(const fs::path& path, const PoseTable& poses) {
  WriteFileAtomic(path, FormatPoseTable(poses));
}

std::string FormatInterRobot(const std::vector<InterRobotRow>& rows) {
  std::string out = CsvHeaderLine(Header(kInterRobotHeader));
  out.reserve(rows.size() * 100);
  CsvLineWriter w(&out);
  for (const InterRobotRow& row : rows) {
    w.Int(row.k).Int(row.observer).Int(row.target).Str(ToString(TypeOf(row.z)));
    std::visit(
        [&](const auto& z) {
          using Z = std::decay_t<decltype(z)>;
          if constexpr (std::is_same_v<Z, PoseMeasurement>) {
            AppendPose(w, z.T_ij);
            w.Empty();
          } else if constexpr (std::is_same_v<Z, OrientationMeasurement>) {
            const Eigen::Quaterniond q = z.R_ij.ToQuaternion();
            w.Empty().Empty().Empty().Double(q.w()).Double(q.x()).Double(q.y()).Double(q.z()).Empty();
          } else if constexpr (std::is_same_v<Z, PositionMeasurement>) {
            w.Double(z.t_ij.x()).Double(z.t_ij.y()).Double(z.t_ij.z());
            w.Empty().Empty().Empty().Empty().Empty();
          } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {
            w.Double(z.tau_ij.x()).Double(z.tau_ij.y()).Double(z.tau_ij.z());
            w.Empty().Empty().Empty().Empty().Empty();
          } else {
            w.Empty().Empty().Empty().Empty().Empty().Empty().Empty().Double(z.d_ij);
          }
        },
        row.z);
    w.End();
  }
  return out;
}

void WriteMeasurementSet(const fs::path& dir, const MeasurementSet& set) {
  fs::create_directories(dir);
  {
    std::string out = CsvHeaderLine(Header(kInitialHeader));
    CsvLineWriter w(&out);
    for (const auto& [robot, T] : set.initial) {
      w.Int(robot);
      AppendPose(w, T);
      w.End();
    }
    WriteFileAtomic(dir / "initial.csv", out);
  }
  {
    std::string out = CsvHeaderLine(Header(kInterTimeHeader));
    out.reserve(set.inter_time.size() * 120);
    CsvLineWriter w(&out);
    for (const InterTimeRow& r : set.inter_time) {
      w.Int(r.k).Int(r.robot);
      AppendPose(w, r.T_prev_curr);
      w.End();
    }
    WriteFileAtomic(dir / "inter_time.csv", out);
  }
  WriteFileAtomic(dir / "inter_robot.csv", FormatInterRobot(set.inter_robot));
  if (set.truth) WritePoseTable(dir / "truth.csv", *set.truth);
  if (set.meta_yaml) WriteFileAtomic(dir / "meta.yaml", *set.meta_yaml);
}

}  // namespace mrloc

namespace mrloc {

void WriteMeasurementSetAtomic(const fs::path& dir, const MeasurementSet& set) {
  fs::path tmp = dir;
  tmp += ".tmp." + std::to_string(::getpid());
  fs::remove_all(tmp);
  WriteMeasurementSet(tmp, set);
  fs::remove_all(dir);
  fs::rename(tmp, dir);
}

std::string FormatPoseCells(const SE3& T) {
  const Eigen::Quaterniond q = T.rotation().ToQuaternion();
  std::string s;
  CsvLineWriter w(&s);
  w.Double(T.translation().x()).Double(T.translation().y()).Double(T.translation().z());
  w.Double(q.w()).Double(q.x()).Double(q.y()).Double(q.z());
  return s;
}

}  // namespace mrloc
