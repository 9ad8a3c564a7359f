#include "datasets/adapters/mrclam.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "datasets/adapters/mrclam_table.h"
#include "datasets/io/covariance_io.h"
#include "datasets/io/csv.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace fs = std::filesystem;
using mrclam::InTimeOrder;
using mrclam::ReadTable;
using mrclam::Row;
namespace {

// The most steps an imported run may have: 1e6 (2.3 days at dt = 0.2 s; MR.CLAM's runs have
// about 4,500). Beyond it a time stamp is more likely wrong than the run that long.
constexpr double kMaxSteps = 1e6;

struct Track {  // a robot's Vicon truth: times and poses
  std::vector<double> t;
  std::vector<std::array<double, 3>> pose;
};

bool HasTruth(const Track& tr, double t, double max_gap) {
  auto it = std::lower_bound(tr.t.begin(), tr.t.end(), t);
  if (it != tr.t.end() && *it == t) return true;
  if (it == tr.t.begin() || it == tr.t.end()) return false;
  return *it - *(it - 1) <= max_gap;
}

std::string Rel(const std::string& prefix, const std::string& path) { return prefix + path; }

std::string RunYaml(const std::string& name, const std::string& prefix, double t0, int steps, double dt,
                    double tolerance, const std::vector<int>& robots, const MrclamNoise& noise) {
  std::ostringstream y;
  y << "# mrloc run imported from UTIAS MR.CLAM by mrloc import mrclam (docs/mrclam.md).\n"
    << "run:\n  name: " << name << "\n  dt: " << FormatDouble(dt) << "\n  t0: " << FormatDouble(t0)
    << "          # Unix time of step 0\n  steps: " << steps << "\n  tolerance: " << FormatDouble(tolerance)
    << "   # a sighting goes to its nearest step\n  relative: " << Rel(prefix, "data/relative.csv")
    << "\n  landmarks: " << Rel(prefix, "data/landmarks.csv") << "   # Landmark_Groundtruth.dat\n  landmark_relative: "
    << Rel(prefix, "data/landmark_relative.csv") << "\n"
    << "ground_truth:\n  source: file\n  file: " << Rel(prefix, "data/ground_truth.csv") << "   # Vicon\n"
    << "robots:\n";
  for (int r : robots) {
    y << "  - id: " << r << "\n    odometry: " << Rel(prefix, "data/robots/" + std::to_string(r) + "/odometry.csv")
      << "\n    odometry_type: velocity   # the commanded (v, omega) of the iRobot Create\n";
    if (noise.OdometryGiven())
      y << "    k_wheel: " << FormatDouble(noise.k_wheel) << "   # calibrated (mrloc calibrate noise)\n    k_yaw: "
        << FormatDouble(noise.k_yaw) << "\n    k_yaw_per_m: " << FormatDouble(noise.k_yaw_per_m)
        << "\n    k_turn: " << FormatDouble(noise.k_turn) << "\n";
  }
  return y.str();
}

}  // namespace

void MrclamNoise::Validate() const {
  for (double v : {k_wheel, k_yaw, k_yaw_per_m, k_turn, robot_range_sigma, robot_bearing_sigma, landmark_range_sigma,
                   landmark_bearing_sigma})
    if (!(v >= 0) || !std::isfinite(v)) throw UsageError("noise: every value must be finite and >= 0");
}

void MrclamImportOptions::Validate() const {
  noise.Validate();
  if (!(dt > 0)) throw UsageError("import mrclam: --dt must be > 0");
  if (!(window >= 0)) throw UsageError("import mrclam: --window must be >= 0");
  if (window > 0 && window < 2 * dt) throw UsageError("import mrclam: --window must be at least 2 dt");
  if (!(max_truth_gap > 0)) throw UsageError("import mrclam: max_truth_gap must be > 0");
  if (!(max_out_of_order >= 0 && max_out_of_order < 1))
    throw UsageError("import mrclam: max_out_of_order must be in [0, 1)");
}

namespace {

// One robot's odometry → data/robots/I/odometry.csv (later duplicate times dropped); its Vicon
// track into *tr and *gt. Returns the odometry's time span.
std::pair<double, double> ImportRobot(const fs::path& dataset, const fs::path& out, int r, const MrclamImportOptions& o,
                                      Track* tr, std::string* gt, MrclamImportReport& rep) {
  std::error_code ec;
  const std::string id = std::to_string(r);
  const fs::path of = dataset / ("Robot" + id + "_Odometry.dat");
  std::string odo = "t,v,omega\n";
  double last = -1e300, first = 0;
  long n = 0;
  for (const Row& row : InTimeOrder(of, ReadTable(of, 3, &rep.truncated_lines), o.max_out_of_order,
                                    &rep.out_of_order_rows, &rep.out_of_order)) {
    if (row.v[0] == last) { ++rep.odometry_duplicates; continue; }
    if (n == 0) first = row.v[0];
    last = row.v[0];
    odo += FormatDouble(row.v[0]) + "," + FormatDouble(row.v[1]) + "," + FormatDouble(row.v[2]) + "\n";
    ++n;
  }
  if (n < 2) throw InputError(of, 0, "fewer than two odometry samples");
  rep.odometry_rows += n;
  WriteFileAtomic(out / "data" / "robots" / id / "odometry.csv", odo);
  // Vicon. A robot without it is imported (its odometry and sightings are written) but is not
  // a robot of the run: its initial pose (Assumption 1) and its errors would be unknown.
  const fs::path gf = dataset / ("Robot" + id + "_Groundtruth.dat");
  const bool has_file = fs::exists(gf, ec);
  for (const Row& row : has_file ? InTimeOrder(gf, ReadTable(gf, 4, &rep.truncated_lines), o.max_out_of_order,
                                               &rep.out_of_order_rows, &rep.out_of_order)
                                 : std::vector<Row>{}) {
    if (!tr->t.empty() && row.v[0] == tr->t.back()) { ++rep.truth_duplicates; continue; }
    if (!tr->t.empty() && row.v[0] - tr->t.back() > o.max_truth_gap) ++rep.truth_gaps;
    tr->t.push_back(row.v[0]);
    tr->pose.push_back({row.v[1], row.v[2], row.v[3]});
    *gt += FormatDouble(row.v[0]) + "," + id + "," + FormatDouble(row.v[1]) + "," + FormatDouble(row.v[2]) + "," +
           FormatDouble(row.v[3]) + "\n";
  }
  if (tr->t.empty()) {
    rep.robots_without_truth.push_back(r);
    rep.warnings.push_back("robot " + id + ": " + (has_file ? gf.filename().string() + " has no rows" : "no " + gf.filename().string()) +
                           ": imported, but not a robot of the run (no initial pose, nothing to score)");
  }
  return {first, last};
}

struct Sighting {
  double t;
  int i, j;
  double range, bearing;
};

// Every robot's sightings of robots (*robots_seen) and of landmarks with a position, in time order.
void ReadSightings(const fs::path& dataset, int R, const std::map<int, int>& subject_of,
                   const std::map<int, std::array<double, 4>>& landmarks, const std::vector<Track>& truth,
                   const MrclamImportOptions& o, std::vector<Sighting>* robots_seen,
                   std::vector<Sighting>* landmarks_seen, MrclamImportReport& rep) {
  std::error_code ec;
  for (int r = 1; r <= R; ++r) {
    const fs::path mf = dataset / ("Robot" + std::to_string(r) + "_Measurement.dat");
    if (!fs::exists(mf, ec)) {
      rep.warnings.push_back("robot " + std::to_string(r) + ": no " + mf.filename().string() + " (no sightings)");
      continue;
    }
    for (const Row& row : ReadTable(mf, 4, &rep.truncated_lines)) {
      const int barcode = row.Id(mf, 1);
      const auto it = subject_of.find(barcode);
      if (it == subject_of.end()) { ++rep.unknown_barcodes; continue; }
      const int s = it->second;
      if (s == r) { ++rep.self_sightings; continue; }
      if (s >= 1 && s <= R) {
        robots_seen->push_back({row.v[0], r, s, row.v[2], row.v[3]});
        if (!HasTruth(truth[r], row.v[0], o.max_truth_gap) || !HasTruth(truth[s], row.v[0], o.max_truth_gap))
          ++rep.sightings_without_truth;
      } else if (landmarks.count(s)) {
        landmarks_seen->push_back({row.v[0], r, s, row.v[2], row.v[3]});
      } else {
        ++rep.landmarks_without_position;  // a subject of Barcodes.dat that is neither a robot nor a known landmark
      }
    }
  }
  auto by_time = [](const Sighting& a, const Sighting& b) { return a.t < b.t; };
  std::stable_sort(robots_seen->begin(), robots_seen->end(), by_time);
  std::stable_sort(landmarks_seen->begin(), landmarks_seen->end(), by_time);
  rep.robot_sightings = static_cast<long>(robots_seen->size());
  rep.landmark_sightings = static_cast<long>(landmarks_seen->size());
}

// A range-and-bearing sighting gives a distance row, a planar bearing row and, the two being
// simultaneous, a position row: the three types on the same data. Landmark sightings likewise.
// With σ_r, σ_b > 0 each row carries its covariance (formats.md §2.1): σ_r²; σ_b²·I₂ in the
// bearing's tangent plane (the out-of-plane direction as uncertain as the in-plane one); and for
// the position d·τ, σ_r² ττᵀ + d²σ_b² (I − ττᵀ).
std::string SightingRows(const std::vector<Sighting>& seen, const char* header, double range_sigma,
                         double bearing_sigma) {
  const bool cov = range_sigma > 0 && bearing_sigma > 0;
  std::string csv = header;
  if (cov) {
    csv.pop_back();
    for (const auto& c : CovarianceColumns()) csv += "," + c;
    csv += "\n";
  }
  const double vr = range_sigma * range_sigma, vb = bearing_sigma * bearing_sigma;
  auto cells = [&](const Covariance& S) {
    if (!cov) return std::string();
    std::string out;
    CsvLineWriter w(&out);
    w.Empty();  // the writer's first cell has no comma: start with one
    AppendCovarianceCells(w, S);
    return out;
  };
  for (const Sighting& s : seen) {
    const std::string head = FormatDouble(s.t) + "," + std::to_string(s.i) + "," + std::to_string(s.j) + ",";
    const double c = std::cos(s.bearing), sn = std::sin(s.bearing);
    const Vec3 tau(c, sn, 0);
    const Mat3 P = vr * tau * tau.transpose() + s.range * s.range * vb * (Mat3::Identity() - tau * tau.transpose());
    csv += head + "distance,,,,,,,," + FormatDouble(s.range) + cells(Covariance::Identity(1, 1) * vr) + "\n";
    csv += head + "bearing," + FormatDouble(c) + "," + FormatDouble(sn) + ",0,,,,," + cells(Covariance::Identity(2, 2) * vb) + "\n";
    csv += head + "position," + FormatDouble(s.range * c) + "," + FormatDouble(s.range * sn) + ",0,,,,," + cells(Covariance(P)) + "\n";
  }
  return csv;
}

// windows/w_NNNN/run.yaml: consecutive windows of o.window seconds, each with the robots that have
// truth at its start.
void WriteWindows(const fs::path& out, const std::vector<int>& with_truth, const std::vector<Track>& truth,
                  double t_start, double tol, const MrclamImportOptions& o, MrclamImportReport& rep) {
  const int wsteps = static_cast<int>(std::lround(o.window / o.dt)) + 1;
  for (int w = 0;; ++w) {
    const double t0 = t_start + w * (wsteps - 1) * o.dt;
    if (t0 + (wsteps - 1) * o.dt > rep.t_end + 1e-9) break;
    std::vector<int> robots;
    for (int r : with_truth) {
      if (HasTruth(truth[r], t0, o.max_truth_gap)) robots.push_back(r);
      else ++rep.windows_dropped_robots;
    }
    if (robots.empty()) continue;
    char name[32];
    std::snprintf(name, sizeof name, "w_%04d", w);
    WriteFileAtomic(out / "windows" / name / "run.yaml", RunYaml(name, "../../", t0, wsteps, o.dt, tol, robots, o.noise));
    ++rep.windows;
  }
}

// The counted drops as warnings, and import.yaml: what was read and what was dropped.
std::string ImportYaml(const fs::path& dataset, int R, double tol, const MrclamImportOptions& o, MrclamImportReport& rep) {
  auto warn = [&](long n, const std::string& what) {
    if (n > 0) rep.warnings.push_back(std::to_string(n) + " " + what);
  };
  warn(rep.out_of_order_rows, "rows out of time order (dropped; each is listed in import.yaml)");
  warn(rep.truncated_lines, "files cut short: a last line with missing numbers and no newline (dropped)");
  warn(rep.odometry_duplicates, "odometry rows with a duplicate time (later ones dropped)");
  warn(rep.truth_duplicates, "ground-truth rows with a duplicate time (later ones dropped)");
  warn(rep.truth_gaps, "gaps of more than " + FormatDouble(o.max_truth_gap) + " s in the ground truth (no truth there)");
  warn(rep.unknown_barcodes, "sightings of unknown barcodes (dropped)");
  warn(rep.self_sightings, "sightings of the observer's own barcode (dropped)");
  warn(rep.landmarks_without_position, "sightings of landmarks without a position in Landmark_Groundtruth.dat (dropped)");
  warn(rep.sightings_without_truth, "robot sightings when the observer or the target has no ground truth (kept)");
  warn(rep.windows_dropped_robots, "(window, robot) pairs left out: the robot has no ground truth at the window's start");
  std::ostringstream y;
  y << "# mrloc import mrclam: what was read and what was dropped\n"
    << "dataset: " << dataset.string() << "\nrobots: " << R << "\ndt: " << FormatDouble(o.dt)
    << "\ntolerance: " << FormatDouble(tol) << "\nt_start: " << FormatDouble(rep.t_start) << "\nsteps: " << rep.steps
    << "\nodometry_rows: " << rep.odometry_rows << "\ntruth_rows: " << rep.truth_rows
    << "\nrobot_sightings: " << rep.robot_sightings << "\nlandmark_sightings: " << rep.landmark_sightings
    << "\nlandmarks_without_position: " << rep.landmarks_without_position
    << "\ntruncated_lines: " << rep.truncated_lines
    << "\nout_of_order_rows: " << rep.out_of_order_rows
    << "\nmax_out_of_order: " << FormatDouble(o.max_out_of_order)
    << "\nrobots_without_truth: [" << [&] {
         std::string l;
         for (int r : rep.robots_without_truth) l += (l.empty() ? "" : ", ") + std::to_string(r);
         return l;
       }() << "]"
    << "\nwindows: " << rep.windows << "\nwarnings:\n";
  for (const auto& w : rep.warnings) y << "  - \"" << w << "\"\n";
  y << "out_of_order:" << (rep.out_of_order.empty() ? " []" : "") << "\n";
  for (const auto& w : rep.out_of_order) y << "  - \"" << w << "\"\n";
  return y.str();
}

}  // namespace

MrclamImportReport ImportMrclam(const fs::path& dataset, const fs::path& out, const MrclamImportOptions& o) {
  o.Validate();
  const double tol = o.tolerance >= 0 ? o.tolerance : o.dt / 2;
  std::error_code ec;
  if (!fs::is_directory(dataset, ec)) throw InputError(dataset, 0, "not a directory");
  int R = 0;
  while (fs::exists(dataset / ("Robot" + std::to_string(R + 1) + "_Odometry.dat"), ec)) ++R;
  if (R == 0) throw InputError(dataset, 0, "no Robot1_Odometry.dat: not an MR.CLAM dataset directory");
  MrclamImportReport rep;
  rep.robots = R;
  // Barcodes: subject → barcode; robots are subjects 1..R, landmarks the others.
  std::map<int, int> subject_of;
  const fs::path barcodes = dataset / "Barcodes.dat", landmark_file = dataset / "Landmark_Groundtruth.dat";
  for (const Row& r : ReadTable(barcodes, 2)) subject_of[r.Id(barcodes, 1)] = r.Id(barcodes, 0);
  std::map<int, std::array<double, 4>> landmarks;
  if (fs::exists(landmark_file, ec))
    for (const Row& r : ReadTable(landmark_file, 5)) landmarks[r.Id(landmark_file, 0)] = {r.v[1], r.v[2], r.v[3], r.v[4]};
  else
    rep.warnings.push_back("no Landmark_Groundtruth.dat: landmark positions unknown, landmark sightings dropped");

  fs::create_directories(out / "data");
  std::vector<Track> truth(R + 1);
  double t_start = -1e300, t_end = 1e300;
  std::string gt = "t,robot,x,y,heading\n";
  std::vector<int> with_truth;  // the robots of the run: those with ground truth
  for (int r = 1; r <= R; ++r) {
    const auto [first, last] = ImportRobot(dataset, out, r, o, &truth[r], &gt, rep);
    if (truth[r].t.empty()) continue;
    with_truth.push_back(r);
    rep.truth_rows += static_cast<long>(truth[r].t.size());
    t_start = std::max({t_start, first, truth[r].t.front()});
    t_end = std::min(t_end, last);
  }
  if (with_truth.empty()) throw InputError(dataset, 0, "no robot has ground truth (RobotN_Groundtruth.dat)");
  WriteFileAtomic(out / "data" / "ground_truth.csv", gt);
  if (!(t_end > t_start + o.dt)) throw InputError(dataset, 0, "the robots' odometry and truth do not overlap in time");
  rep.t_start = t_start;
  if ((t_end - t_start) / o.dt > kMaxSteps)
    throw InputError(dataset, 0, "the robots' common time span, " + FormatDouble(t_end - t_start) + " s, is more than " +
                                     FormatDouble(kMaxSteps) + " steps of dt: a time stamp is likely wrong");
  rep.steps = static_cast<int>(std::floor((t_end - t_start) / o.dt + 1e-9)) + 1;
  rep.t_end = t_start + (rep.steps - 1) * o.dt;

  std::vector<Sighting> robots_seen, landmarks_seen;
  ReadSightings(dataset, R, subject_of, landmarks, truth, o, &robots_seen, &landmarks_seen, rep);
  WriteFileAtomic(out / "data" / "relative.csv", SightingRows(robots_seen, "t,observer,target,type,x,y,z,qw,qx,qy,qz,d\n",
                                                             o.noise.robot_range_sigma, o.noise.robot_bearing_sigma));
  // The landmarks' positions; their standard deviations (Landmark_Groundtruth.dat) are not used.
  std::string lm = "landmark,x,y,z\n";
  for (const auto& [id, v] : landmarks)
    lm += std::to_string(id) + "," + FormatDouble(v[0]) + "," + FormatDouble(v[1]) + ",0\n";
  WriteFileAtomic(out / "data" / "landmarks.csv", lm);
  WriteFileAtomic(out / "data" / "landmark_relative.csv",
                  SightingRows(landmarks_seen, "t,observer,landmark,type,x,y,z,qw,qx,qy,qz,d\n",
                               o.noise.landmark_range_sigma, o.noise.landmark_bearing_sigma));
  WriteFileAtomic(out / "run.yaml", RunYaml(out.filename().string(), "", t_start, rep.steps, o.dt, tol, with_truth, o.noise));
  if (o.window > 0) WriteWindows(out, with_truth, truth, t_start, tol, o, rep);
  WriteFileAtomic(out / "import.yaml", ImportYaml(dataset, R, tol, o, rep));
  return rep;
}

}  // namespace mrloc
