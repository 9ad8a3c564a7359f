// Over 400 lines: one reader and writer per file of the measurement set (docs/formats.md §2),
// which share the row checks; splitting per file would spread those checks.
#include "datasets/io/measurement_io.h"

#include <cmath>
#include <set>
#include <sstream>

#include "datasets/io/covariance_io.h"
#include "datasets/io/csv.h"
#include "datasets/io/outlier_io.h"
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
// inter_landmark.csv has inter_robot.csv's columns with `landmark` in place of `target`.
constexpr std::string_view kInterLandmarkHeader[] = {"k",  "observer", "landmark", "type",
                                                     "x",  "y",        "z",        "qw",
                                                     "qx", "qy",       "qz",       "d"};
constexpr std::string_view kLandmarksHeader[] = {"landmark", "x", "y", "z"};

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

// The header line of a file with these columns, and the covariance columns if `with_cov`.
template <std::size_t N>
std::string HeaderLine(const std::string_view (&names)[N], bool with_cov) {
  std::vector<std::string_view> h = Header(names);
  if (with_cov)
    for (const auto& c : CovarianceColumns()) h.push_back(c);
  return CsvHeaderLine(h);
}

void AppendPose(CsvLineWriter& w, const SE3& T) {
  const Vec3& t = T.translation();
  const Eigen::Quaterniond q = T.rotation().ToQuaternion();
  w.Double(t.x()).Double(t.y()).Double(t.z()).Double(q.w()).Double(q.x()).Double(q.y()).Double(q.z());
}

std::map<int, SE3> ReadInitial(const fs::path& path, std::map<int, Mat6>* cov) {
  CsvReader r(path, Header(kInitialHeader));
  const bool with_cov = HasCovarianceColumns(r, std::size(kInitialHeader));
  std::map<int, SE3> initial;
  while (r.Next()) {
    const int robot = ReadRobot(r, 0, nullptr);
    const SE3 T = ReadPose(r, 1);
    if (!initial.emplace(robot, T).second) r.Fail("duplicate robot " + std::to_string(robot));
    if (with_cov) (*cov)[robot] = ReadCovarianceCells(r, std::size(kInitialHeader), 6);
  }
  if (initial.empty()) throw InputError(path, 0, "no robots: at least one row is needed");
  return initial;
}

std::vector<InterTimeRow> ReadInterTime(const fs::path& path, const std::map<int, SE3>& initial) {
  CsvReader r(path, Header(kInterTimeHeader));
  const bool with_cov = HasCovarianceColumns(r, std::size(kInterTimeHeader));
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
    rows.push_back({k, robot, ReadPose(r, 2), r.line(),
                    with_cov ? ReadCovarianceCells(r, std::size(kInterTimeHeader), 6) : Covariance()});
    k_prev = k;
  }
  if (!rows.empty()) close_step(k_prev, 0);
  return rows;
}

// The type cell (column 3) and the measurement cells (4..11) of an inter_robot.csv-shaped row:
// x,y,z = 4..6, quaternion = 7..10, d = 11. Cells the type does not use must be empty.
Measurement ReadCells(const CsvReader& r) {
  auto require_empty = [&](std::string_view type, std::initializer_list<std::size_t> cols) {
    for (std::size_t c : cols) {
      if (!r.Empty(c)) {
        r.Fail("cell '" + std::string(kInterRobotHeader[c]) + "' must be empty for type " +
               std::string(type));
      }
    }
  };
  const std::string_view type_name = r.Str(3);
  const auto type = ParseMeasurementType(type_name);
  if (!type) {
    r.Fail("unknown type '" + std::string(type_name) +
           "' (known: pose, orientation, position, bearing, distance)");
  }
  switch (*type) {
    case MeasurementType::kPose:
      require_empty(type_name, {11});
      return PoseMeasurement{ReadPose(r, 4)};
    case MeasurementType::kOrientation:
      require_empty(type_name, {4, 5, 6, 11});
      return OrientationMeasurement{ReadQuaternion(r, 7)};
    case MeasurementType::kPosition:
      require_empty(type_name, {7, 8, 9, 10, 11});
      return PositionMeasurement{ReadVec3(r, 4)};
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
      return BearingMeasurement{tau / n};
    }
    case MeasurementType::kDistance: {
      require_empty(type_name, {4, 5, 6, 7, 8, 9, 10});
      const double d = r.Double(11);
      if (d < 0) r.Fail("distance d = " + std::string(r.Str(11)) + " is negative");
      return DistanceMeasurement{d};
    }
  }
  return {};
}

void CheckLastStep(const CsvReader& r, int k, int last_inter_time_step) {
  if (k > last_inter_time_step) {
    r.Fail("step k = " + std::to_string(k) + " is after the last inter-time step " +
           std::to_string(last_inter_time_step));
  }
}

// k (cell 0, in order, within the inter-time steps) and the observer (cell 1) of an
// inter_robot.csv- or inter_landmark.csv-shaped row.
template <typename Row>
void ReadStepAndObserver(const CsvReader& r, const std::vector<Row>& rows, const std::map<int, SE3>& initial,
                         int last_inter_time_step, Row* row) {
  row->k = r.Int(0);
  CheckStepOrder(r, row->k, rows.empty() ? 0 : rows.back().k, 0);
  CheckLastStep(r, row->k, last_inter_time_step);
  row->observer = ReadRobot(r, 1, &initial);
}

std::vector<InterRobotRow> ReadInterRobot(const fs::path& path, const std::map<int, SE3>& initial,
                                          int last_inter_time_step) {
  CsvReader r(path, Header(kInterRobotHeader));
  const bool with_cov = HasCovarianceColumns(r, std::size(kInterRobotHeader));
  std::vector<InterRobotRow> rows;
  while (r.Next()) {
    InterRobotRow row;
    ReadStepAndObserver(r, rows, initial, last_inter_time_step, &row);
    row.target = ReadRobot(r, 2, &initial);
    if (row.observer == row.target) r.Fail("observer and target are both robot " + std::to_string(row.target));
    row.z = ReadCells(r);
    if (with_cov) row.cov = ReadCovarianceCells(r, std::size(kInterRobotHeader), TangentDim(TypeOf(row.z)));
    row.source_line = r.line();
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::map<int, Vec3> ReadLandmarkMap(const fs::path& path) {
  CsvReader r(path, Header(kLandmarksHeader));
  std::map<int, Vec3> landmarks;
  while (r.Next()) {
    const int id = r.Int(0);
    if (!landmarks.emplace(id, ReadVec3(r, 1)).second) r.Fail("duplicate landmark " + std::to_string(id));
  }
  return landmarks;
}

namespace {

std::vector<LandmarkRow> ReadInterLandmark(const fs::path& path, const std::map<int, SE3>& initial,
                                           const std::map<int, Vec3>& landmarks, int last_inter_time_step) {
  CsvReader r(path, Header(kInterLandmarkHeader));
  const bool with_cov = HasCovarianceColumns(r, std::size(kInterLandmarkHeader));
  std::vector<LandmarkRow> rows;
  while (r.Next()) {
    LandmarkRow row;
    ReadStepAndObserver(r, rows, initial, last_inter_time_step, &row);
    row.landmark = r.Int(2);
    const auto it = landmarks.find(row.landmark);
    if (it == landmarks.end()) r.Fail("landmark " + std::to_string(row.landmark) + " is not in landmarks.csv");
    row.p_0l = it->second;
    row.z = ReadCells(r);
    if (!IsPointType(TypeOf(row.z)))
      r.Fail("type " + std::string(r.Str(3)) + ": a landmark is a point, so only position, bearing and distance");
    if (with_cov) row.cov = ReadCovarianceCells(r, std::size(kInterLandmarkHeader), TangentDim(TypeOf(row.z)));
    row.source_line = r.line();
    rows.push_back(std::move(row));
  }
  return rows;
}

PoseTable ReadPoses(const fs::path& path, const std::map<int, SE3>* initial, CovarianceTable* cov = nullptr) {
  CsvReader r(path, Header(kPoseHeader));
  const bool with_cov = HasCovarianceColumns(r, std::size(kPoseHeader));
  PoseTable poses;
  int k_prev = 0;
  while (r.Next()) {
    const int k = r.Int(0);
    CheckStepOrder(r, k, k_prev, 0);
    const int robot = ReadRobot(r, 1, initial);
    if (!poses.emplace(PoseId{robot, k}, ReadPose(r, 2)).second) {
      r.Fail("duplicate row for robot " + std::to_string(robot) + " at k = " + std::to_string(k));
    }
    if (with_cov && cov) (*cov)[PoseId{robot, k}] = ReadCovarianceCells(r, std::size(kPoseHeader), 6);
    k_prev = k;
  }
  return poses;
}

}  // namespace

PoseTable ReadPoseTable(const fs::path& path, CovarianceTable* cov) { return ReadPoses(path, nullptr, cov); }

Measurement ReadMeasurementCells(const CsvReader& r) { return ReadCells(r); }
SE3 ReadPoseCells(const CsvReader& r, std::size_t col) { return ReadPose(r, col); }

MeasurementSet ReadMeasurementSet(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError(dir, 0, "measurement set directory not found");
  if (!fs::is_directory(dir, ec)) throw InputError(dir, 0, "not a directory");
  MeasurementSet set;
  set.source = dir;
  set.initial = ReadInitial(dir / "initial.csv", &set.initial_cov);
  set.inter_time = ReadInterTime(dir / "inter_time.csv", set.initial);
  const int K = set.inter_time.empty() ? 0 : set.inter_time.back().k;
  set.inter_robot = ReadInterRobot(dir / "inter_robot.csv", set.initial, K);
  const bool has_landmarks = fs::exists(dir / "landmarks.csv", ec);
  const bool has_sightings = fs::exists(dir / "inter_landmark.csv", ec);
  if (has_sightings && !has_landmarks)
    throw InputError(dir / "landmarks.csv", 0, "missing: inter_landmark.csv needs the landmark positions");
  if (has_landmarks) set.landmarks = ReadLandmarkMap(dir / "landmarks.csv");
  if (has_sightings) set.landmark_rows = ReadInterLandmark(dir / "inter_landmark.csv", set.initial, set.landmarks, K);
  if (fs::exists(dir / "truth.csv", ec)) set.truth = ReadPoses(dir / "truth.csv", &set.initial);
  if (fs::exists(dir / "meta.yaml", ec)) set.meta_yaml = ReadFileToString(dir / "meta.yaml");
  if (fs::exists(dir / "outliers.csv", ec)) set.outliers = ReadOutliers(dir / "outliers.csv", set.inter_robot);
  return set;
}

std::string FormatPoseTable(const PoseTable& poses, const CovarianceTable& cov) {
  bool with_cov = !poses.empty();
  for (const auto& [id, T] : poses) with_cov = with_cov && cov.count(id);
  std::string out = HeaderLine(kPoseHeader, with_cov);
  out.reserve(poses.size() * (with_cov ? 400 : 120));
  CsvLineWriter w(&out);
  for (const auto& [id, T] : poses) {
    w.Int(id.k).Int(id.robot);
    AppendPose(w, T);
    if (with_cov) AppendCovarianceCells(w, cov.at(id));
    w.End();
  }
  return out;
}

void WritePoseTable(const fs::path& path, const PoseTable& poses, const CovarianceTable& cov) {
  WriteFileAtomic(path, FormatPoseTable(poses, cov));
}

namespace {

// The type cell and the measurement cells of an inter_robot.csv-shaped row.
void AppendMeasurementCells(CsvLineWriter& w, const Measurement& m) {
  w.Str(ToString(TypeOf(m)));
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
      m);
}

// inter_robot.csv and inter_landmark.csv: `other` is the target or the landmark.
template <class Row, std::size_t N, class Other>
std::string FormatSightings(const std::vector<Row>& rows, const std::string_view (&header)[N], Other other) {
  const bool with_cov = EveryRowHasCovariance(rows);
  std::string out = HeaderLine(header, with_cov);
  out.reserve(rows.size() * (with_cov ? 300 : 100));
  CsvLineWriter w(&out);
  for (const Row& row : rows) {
    w.Int(row.k).Int(row.observer).Int(other(row));
    AppendMeasurementCells(w, row.z);
    if (with_cov) AppendCovarianceCells(w, row.cov);
    w.End();
  }
  return out;
}

}  // namespace

std::string FormatInterRobot(const std::vector<InterRobotRow>& rows) {
  return FormatSightings(rows, kInterRobotHeader, [](const InterRobotRow& r) { return r.target; });
}

std::string FormatLandmarks(const std::map<int, Vec3>& landmarks) {
  std::string out = CsvHeaderLine(Header(kLandmarksHeader));
  CsvLineWriter w(&out);
  for (const auto& [id, p] : landmarks) {
    w.Int(id).Double(p.x()).Double(p.y()).Double(p.z());
    w.End();
  }
  return out;
}

std::string FormatInterLandmark(const std::vector<LandmarkRow>& rows) {
  return FormatSightings(rows, kInterLandmarkHeader, [](const LandmarkRow& r) { return r.landmark; });
}

void WriteMeasurementSet(const fs::path& dir, const MeasurementSet& set) {
  // No create_directories(dir) here: each file's write makes its parent, where an interrupt
  // cannot have just removed it (AtomicOutputFile), so an interrupted set leaves nothing.
  {
    bool with_cov = !set.initial_cov.empty();
    for (const auto& [robot, T] : set.initial) with_cov = with_cov && set.initial_cov.count(robot);
    std::string out = HeaderLine(kInitialHeader, with_cov);
    CsvLineWriter w(&out);
    for (const auto& [robot, T] : set.initial) {
      w.Int(robot);
      AppendPose(w, T);
      if (with_cov) AppendCovarianceCells(w, set.initial_cov.at(robot));
      w.End();
    }
    WriteFileAtomic(dir / "initial.csv", out);
  }
  {
    const bool with_cov = EveryRowHasCovariance(set.inter_time);
    std::string out = HeaderLine(kInterTimeHeader, with_cov);
    out.reserve(set.inter_time.size() * (with_cov ? 400 : 120));
    CsvLineWriter w(&out);
    for (const InterTimeRow& r : set.inter_time) {
      w.Int(r.k).Int(r.robot);
      AppendPose(w, r.T_prev_curr);
      if (with_cov) AppendCovarianceCells(w, r.cov);
      w.End();
    }
    WriteFileAtomic(dir / "inter_time.csv", out);
  }
  WriteFileAtomic(dir / "inter_robot.csv", FormatInterRobot(set.inter_robot));
  if (!set.landmarks.empty() || !set.landmark_rows.empty()) {
    WriteFileAtomic(dir / "landmarks.csv", FormatLandmarks(set.landmarks));
    WriteFileAtomic(dir / "inter_landmark.csv", FormatInterLandmark(set.landmark_rows));
  }
  if (set.truth) WritePoseTable(dir / "truth.csv", *set.truth);
  if (set.meta_yaml) WriteFileAtomic(dir / "meta.yaml", *set.meta_yaml);
  if (set.outliers) WriteFileAtomic(dir / "outliers.csv", FormatOutliers(*set.outliers));
}

}  // namespace mrloc

namespace mrloc {

void WriteMeasurementSetAtomic(const fs::path& dir, const MeasurementSet& set) {
  Temporary tmp(dir);
  tmp.Create([&] {
    fs::remove_all(tmp.path());
    fs::create_directories(tmp.path());
  });
  WriteMeasurementSet(tmp.path(), set);
  tmp.Commit();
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
