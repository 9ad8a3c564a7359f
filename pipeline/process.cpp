// Over 400 lines: one stage per block of RunProcess. Splitting it into one unit per stage, with a
// stage runner, is the open part of issue 12 (docs/architecture.md).
#include "pipeline/process.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <atomic>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "calib/camera_io.h"
#include <opencv2/imgcodecs.hpp>
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/odometry/diff_drive.h"
#include "estimate/common/error.h"
#include "evaluate/errors.h"
#include "evaluate/plot.h"
#include "pipeline/batch.h"
#include "pipeline/config.h"
#include "pipeline/image_stages.h"
#include "pipeline/run.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {

// FNV-1a over strings and over files' path, size and modification time.
class Fingerprint {
 public:
  Fingerprint& Add(const std::string& s) {
    for (unsigned char c : s) h_ = (h_ ^ c) * 1099511628211ull;
    h_ = (h_ ^ 0xff) * 1099511628211ull;
    return *this;
  }
  Fingerprint& File(const fs::path& p) {
    std::error_code ec;
    Add(p.string());
    const auto size = fs::file_size(p, ec);
    Add(ec ? std::string("missing") : std::to_string(size));
    const auto t = fs::last_write_time(p, ec);
    Add(ec ? std::string("-") : std::to_string(t.time_since_epoch().count()));
    return *this;
  }
  // An image list and every file it names.
  Fingerprint& ImageList(const fs::path& csv) {
    File(csv);
    for (const ImageListRow& row : ReadImageList(csv)) File(row.path);
    return *this;
  }
  std::string Hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  std::uint64_t h_ = 1469598103934665603ull;
};

bool UpToDate(const fs::path& stage, const std::string& fp, bool force) {
  if (force) return false;
  std::ifstream in(stage / ".fingerprint");
  std::string s;
  return in && std::getline(in, s) && s == fp;
}
void MarkDone(const fs::path& stage, const std::string& fp) { WriteFileAtomic(stage / ".fingerprint", fp + "\n"); }


SE3 ReadPose(const CsvReader& r, std::size_t first) {
  const double qw = r.Double(first + 3), qx = r.Double(first + 4), qy = r.Double(first + 5), qz = r.Double(first + 6);
  const double n = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  if (!(std::abs(n - 1) <= 1e-6)) throw InputError(r.path(), r.line(), "quaternion norm is not 1");
  return SE3(SO3::FromQuaternion(qw, qx, qy, qz), Vec3(r.Double(first), r.Double(first + 1), r.Double(first + 2)));
}

std::string CovHeader() {
  std::string s;
  const char* ax[6] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) s += std::string(",cov_") + ax[r] + "_" + ax[c];
  return s;
}

struct Timer {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double Seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

// Ground-truth samples of one robot, sorted by time.
struct TruthSample {
  double t;
  SE3 T;
};

SE3 Interpolate(const SE3& a, const SE3& b, double f) {
  const Vec3 w = (a.rotation().Inverse() * b.rotation()).Log();
  return SE3(a.rotation() * SO3::Exp(f * w), (1 - f) * a.translation() + f * b.translation());
}

// A stage's warnings, kept beside its outputs so that a cached stage reports them again.
void SaveWarnings(const fs::path& stage, const std::vector<std::string>& warnings) {
  std::string s;
  for (const auto& w : warnings) s += w + "\n";
  WriteFileAtomic(stage / "warnings.txt", s);
}
void LoadWarnings(const fs::path& stage, std::vector<std::string>* out) {
  std::ifstream in(stage / "warnings.txt");
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out->push_back(line);
}

}  // namespace

ProcessReport RunProcess(const ProcessRequest& req, const CommandIo& io) {
  const RunConfig run = LoadRunConfig(req.run_dir);
  for (const auto& v : req.variants) CheckVariant(v, "process");
  for (const auto& e : req.estimators) (void)MakeEstimator(e, req.config);  // validates names and config
  std::ostream& log = io.log ? *io.log : std::cerr;
  const bool talk = io.log != nullptr;
  ProcessReport rep;
  rep.robots = static_cast<int>(run.robots.size());
  const fs::path stages = req.out / "stages";
  fs::create_directories(stages);
  const std::string options_fp = RunConfigYaml(run);
  auto stage_done = [&](const std::string& name, bool cached, const Timer& t) {
    rep.stages.push_back({name, cached, t.Seconds()});
    if (talk) log << "mrloc process: " << name << (cached ? " (cached)" : "") << "\n";
  };
  const double tol = run.Tolerance();
  Fingerprint upstream;  // of every stage feeding the measurement set
  upstream.Add("measurements v2").Add(options_fp);
  for (const auto& v : req.variants) upstream.Add(v);
  auto read_fp = [](const fs::path& stage) {
    std::ifstream in(stage / ".fingerprint");
    std::string s;
    std::getline(in, s);
    return s;
  };

  // 0. Calibration check: every camera and the target map read and agree with the images.
  {
    Timer timer;
    std::optional<TargetMap> map;
    if (!run.targets.empty()) map = ReadTargetMap(run.Path(run.targets));
    auto check_images = [&](const std::string& camera_file, const std::string& images_csv) {
      const PinholeCamera cam = ReadCamera(run.Path(camera_file));
      for (const ImageListRow& row : ReadImageList(run.Path(images_csv))) {
        const fs::path& f = row.path;
        const cv::Mat im = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
        if (im.empty()) continue;  // the detect stage counts unreadable frames
        if (im.cols != cam.width || im.rows != cam.height)
          throw InputError(run.Path(camera_file), 0, "is for " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                                                         " images, but " + f.string() + " is " + std::to_string(im.cols) +
                                                         "x" + std::to_string(im.rows));
        break;  // the first readable image
      }
    };
    for (const auto& r : run.robots) {
      if (map && map->TagsOf(r.id).empty())
        rep.warnings.push_back("robot " + std::to_string(r.id) + " has no tags in " + run.targets + ": no one can see it");
      if (r.images.empty()) continue;
      const RobotRig* rig = map ? map->FindRobot(r.id) : nullptr;
      if (!rig || !rig->has_camera)
        throw InputError(run.Path(run.targets), 0, "robot " + std::to_string(r.id) + " has images but no T_body_cam");
      check_images(r.camera, r.images);
    }
    if (run.truth_source == TruthSource::kOverhead) {
      ReadOverhead(run.Path(run.truth_pose));
      check_images(run.truth_camera, run.truth_images);
    }
    stage_done("calibration check", false, timer);
  }

  // 1. Odometry fusion → inter_time rows.
  int steps = run.steps;
  {
    Timer timer;
    const fs::path dir = stages / "odometry";
    Fingerprint fp;
    fp.Add("odometry v1").Add(options_fp);
    for (const auto& r : run.robots) {
      fp.File(run.Path(r.odometry));
      if (!r.gyro.empty()) fp.File(run.Path(r.gyro));
      if (!r.visual_odometry.empty()) fp.File(run.Path(r.visual_odometry));
    }
    const bool cached = UpToDate(dir, fp.Hex(), req.force);
    if (!cached) {
      fs::create_directories(dir);
      std::map<int, OdometryIntegrator> odo;
      std::map<int, std::vector<OdometrySample>> gyro;
      std::map<int, std::vector<VisualOdometryRow>> vo;
      int reach = std::numeric_limits<int>::max();
      std::vector<std::string> warnings;
      for (const auto& r : run.robots) {
        const OdometryKind kind = r.odometry_type;
        auto samples = ReadOdometry(run.Path(r.odometry), kind);
        if (samples.size() < 2) throw InputError(run.Path(r.odometry), 0, "needs at least two samples");
        OdometryIntegrator it(kind, r.wheel, std::move(samples));
        if (it.t_begin() > run.t0 + 1e-9)
          throw InputError(run.Path(r.odometry), 0, "starts at t = " + FormatDouble(it.t_begin()) +
                                                        ", after step 0 (t0 = " + FormatDouble(run.t0) + ")");
        for (const auto& [t, len] : it.Gaps())
          warnings.push_back("robot " + std::to_string(r.id) + ": odometry gap of " + FormatDouble(len) + " s at t = " +
                             FormatDouble(t) + " (integrated across)");
        reach = std::min(reach, static_cast<int>(std::floor((it.t_end() - run.t0) / run.dt + 1e-9)) + 1);
        if (!r.gyro.empty()) gyro[r.id] = ReadGyro(run.Path(r.gyro));
        if (!r.visual_odometry.empty()) vo[r.id] = ReadVisualOdometry(run.Path(r.visual_odometry));
        odo.emplace(r.id, std::move(it));
      }
      if (steps == 0) steps = reach;
      if (steps > reach) {
        warnings.push_back("odometry reaches step " + std::to_string(reach - 1) + " only; run.steps " +
                           std::to_string(steps) + " cut to " + std::to_string(reach));
        steps = reach;
      }
      std::string csv = "k,robot,x,y,z,qw,qx,qy,qz" + CovHeader() + "\n";
      std::map<int, long> vo_used;
      for (int k = 1; k < steps; ++k)
        for (const auto& r : run.robots) {
          const double ta = run.t0 + (k - 1) * run.dt, tb = run.t0 + k * run.dt;
          PlanarIncrement inc = odo.at(r.id).Between(ta, tb);
          if (gyro.count(r.id)) FuseYaw(&inc, IntegrateGyro(gyro[r.id], ta, tb), r.gyro_sigma * r.gyro_sigma * run.dt);
          if (vo.count(r.id)) {
            // The VO row spanning this step, both ends within the association tolerance.
            const auto& rows = vo[r.id];
            auto it = std::lower_bound(rows.begin(), rows.end(), ta - tol,
                                       [](const VisualOdometryRow& v, double t) { return v.t0 < t; });
            for (; it != rows.end() && it->t0 <= ta + tol; ++it)
              if (std::abs(it->t1 - tb) <= tol) {
                FuseIncrement(&inc, it->z, it->var.asDiagonal());
                ++vo_used[r.id];
                break;
              }
          }
          csv += std::to_string(k) + "," + std::to_string(r.id) + "," + FormatPoseCells(inc.ToSE3());
          const Mat6 S = inc.TangentCovariance();
          for (int a = 0; a < 6; ++a)
            for (int b = a; b < 6; ++b) { csv += ","; csv += FormatDouble(S(a, b)); }
          csv += "\n";
        }
      WriteFileAtomic(dir / "inter_time.csv", csv);
      for (const auto& [id, rows] : vo) {
        const long used = vo_used[id];
        if (used < static_cast<long>(rows.size()))
          warnings.push_back("robot " + std::to_string(id) + ": " + std::to_string(rows.size() - used) + " of " +
                             std::to_string(rows.size()) + " visual-odometry rows do not span a polling step within " +
                             FormatDouble(tol) + " s (not fused)");
      }
      SaveWarnings(dir, warnings);
      WriteFileAtomic(dir / "steps.txt", std::to_string(steps) + "\n");
      MarkDone(dir, fp.Hex());
    }
    {
      std::ifstream in(dir / "steps.txt");
      in >> steps;
    }
    LoadWarnings(dir, &rep.warnings);
    upstream.Add(read_fp(dir));
    stage_done("odometry", cached, timer);
  }
  rep.steps = steps;
  if (steps < 2) throw InputError(run.dir / "run.yaml", 0, "the run has fewer than 2 steps");
  const int K = steps - 1;

  // 2. Detection on each robot's camera → inter_robot pose rows.
  DetectRequest base;
  base.dt = run.dt;
  base.t0 = run.t0;
  base.tolerance = tol;
  base.jobs = req.jobs;
  for (const auto& r : run.robots) {
    if (r.images.empty()) continue;
    Timer timer;
    const fs::path dir = stages / ("detect_" + std::to_string(r.id));
    Fingerprint fp;
    fp.Add("detect v1").Add(options_fp).Add(std::to_string(r.id)).File(run.Path(r.camera)).File(run.Path(run.targets));
    fp.ImageList(run.Path(r.images));
    const bool cached = UpToDate(dir, fp.Hex(), req.force);
    if (!cached) {
      DetectRequest d = base;
      d.images_csv = run.Path(r.images);
      d.camera = run.Path(r.camera);
      d.targets = run.Path(run.targets);
      d.observer = r.id;
      d.out = dir;
      const TargetMap map = ReadTargetMap(d.targets);
      d.detector.family = map.family;
      const DetectReport dr = RunDetect(d, io);  // its progress bar or lines
      std::vector<std::string> warnings;
      for (const auto& x : dr.warnings) warnings.push_back("robot " + std::to_string(r.id) + " camera: " + x);
      SaveWarnings(dir, warnings);
      MarkDone(dir, fp.Hex());
    }
    LoadWarnings(dir, &rep.warnings);
    upstream.Add(read_fp(dir));
    stage_done("detect robot " + std::to_string(r.id), cached, timer);
  }

  // 3. Ground truth at the steps.
  {
    Timer timer;
    const fs::path dir = stages / "truth";
    Fingerprint fp;
    fp.Add("truth v1").Add(options_fp).Add(std::to_string(steps));
    if (run.truth_source == TruthSource::kOverhead) {
      fp.File(run.Path(run.truth_camera)).File(run.Path(run.truth_pose)).File(run.Path(run.targets));
      fp.ImageList(run.Path(run.truth_images));
    } else {
      fp.File(run.Path(run.truth_file));
    }
    const bool cached = UpToDate(dir, fp.Hex(), req.force);
    if (!cached) {
      fs::create_directories(dir);
      std::string warnings;
      if (run.truth_source == TruthSource::kOverhead) {
        DetectRequest d = base;
        d.images_csv = run.Path(run.truth_images);
        d.camera = run.Path(run.truth_camera);
        d.targets = run.Path(run.targets);
        d.overhead = run.Path(run.truth_pose);
        d.overhead_options.body_z = run.body_z;
        d.out = dir;
        d.detector.family = ReadTargetMap(d.targets).family;
        const DetectReport dr = RunDetect(d, io);
        for (const auto& x : dr.warnings) warnings += "overhead camera: " + x + "\n";
      } else {
        // t,robot,x,y,z,qw,qx,qy,qz or t,robot,x,y,heading; linear/slerp interpolation onto the
        // steps between samples at most `tol` + dt apart in time.
        const fs::path file = run.Path(run.truth_file);
        std::map<int, std::vector<TruthSample>> samples;
        {
          std::ifstream in(file);
          std::string header;
          std::getline(in, header);
          const bool planar = header.rfind("t,robot,x,y,heading", 0) == 0;
          CsvReader r(file, planar ? std::vector<std::string_view>{"t", "robot", "x", "y", "heading"}
                                   : std::vector<std::string_view>{"t", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"});
          long duplicates = 0;
          while (r.Next()) {
            TruthSample s;
            s.t = r.Double(0);
            const int robot = r.Int(1);
            s.T = planar ? SE3(SO3::FromAxisAngle(Vec3::UnitZ(), r.Double(4)), Vec3(r.Double(2), r.Double(3), 0.0))
                         : ReadPose(r, 2);
            auto& v = samples[robot];
            if (!v.empty() && s.t < v.back().t)
              throw InputError(file, r.line(), "time goes backwards for robot " + std::to_string(robot));
            if (!v.empty() && s.t == v.back().t) { ++duplicates; continue; }
            v.push_back(s);
          }
          if (duplicates) warnings += "ground truth: " + std::to_string(duplicates) + " duplicate time(s) ignored\n";
        }
        std::map<std::pair<int, int>, std::string> rows;  // (k, robot) → cells, in k order
        for (const auto& rc : run.robots) {
          const auto it = samples.find(rc.id);
          long missing = 0;
          for (int k = 0; k <= K; ++k) {
            const double t = run.t0 + k * run.dt;
            const auto& v = it == samples.end() ? std::vector<TruthSample>{} : it->second;
            auto hi = std::lower_bound(v.begin(), v.end(), t, [](const TruthSample& s, double x) { return s.t < x; });
            std::optional<SE3> T;
            if (hi != v.end() && std::abs(hi->t - t) <= 1e-9) T = hi->T;
            else if (hi != v.end() && hi != v.begin()) {
              const auto lo = hi - 1;
              if (hi->t - lo->t <= run.dt + 2 * tol) T = Interpolate(lo->T, hi->T, (t - lo->t) / (hi->t - lo->t));
            }
            if (!T) { ++missing; continue; }
            rows[{k, rc.id}] = std::to_string(k) + "," + std::to_string(rc.id) + "," + FormatPoseCells(*T) + "\n";
          }
          if (missing) warnings += "ground truth: robot " + std::to_string(rc.id) + " has no truth at " +
                                   std::to_string(missing) + " of " + std::to_string(steps) + " steps (gaps)\n";
        }
        std::string csv = "k,robot,x,y,z,qw,qx,qy,qz\n";
        for (const auto& [key, row] : rows) csv += row;
        WriteFileAtomic(dir / "truth.csv", csv);
      }
      WriteFileAtomic(dir / "warnings.txt", warnings);  // one line each, as SaveWarnings
      MarkDone(dir, fp.Hex());
    }
    LoadWarnings(dir, &rep.warnings);
    upstream.Add(read_fp(dir));
    stage_done("ground truth (" + std::string(NameOf(run.truth_source)) + ")", cached, timer);
  }

  // 4. Assemble the measurement set (and 5. its projections), unless nothing upstream changed.
  if (!run.relative.empty()) upstream.File(run.Path(run.relative));
  if (!run.landmarks.empty()) upstream.File(run.Path(run.landmarks));
  if (!run.landmark_relative.empty()) upstream.File(run.Path(run.landmark_relative));
  MeasurementSet set;
  rep.measurements = req.out / "measurements" / "pose";
  const fs::path mdir = req.out / "measurements";
  const bool measurements_cached = UpToDate(mdir, upstream.Hex(), req.force) && fs::exists(rep.measurements / "truth.csv");
  if (measurements_cached) {
    Timer timer;
    set = ReadMeasurementSet(rep.measurements);
    rep.inter_robot_rows = static_cast<long>(set.inter_robot.size());
    rep.landmark_rows = static_cast<long>(set.landmark_rows.size());
    rep.truth_rows = set.truth ? static_cast<long>(set.truth->size()) : 0;
    LoadWarnings(mdir, &rep.warnings);
    stage_done("measurement set and projections", true, timer);
  } else {
    Timer timer;
    const size_t warnings_before = rep.warnings.size();
    // Inter-time.
    {
      CsvReader r(stages / "odometry" / "inter_time.csv", {"k", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"});
      while (r.Next()) set.inter_time.push_back({r.Int(0), r.Int(1), ReadPose(r, 2), r.line()});
    }
    // Inter-robot: every camera, then the precomputed file.
    for (const auto& rc : run.robots) {
      if (rc.images.empty()) continue;
      CsvReader r(stages / ("detect_" + std::to_string(rc.id)) / "inter_robot.csv",
                  {"k", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
      while (r.Next()) {
        const int k = r.Int(0);
        if (k > K) continue;
        set.inter_robot.push_back({k, r.Int(1), r.Int(2), PoseMeasurement{ReadPose(r, 4)}, r.line()});
      }
    }
    std::set<int> ids;
    for (const auto& rc : run.robots) ids.insert(rc.id);
    // relative.csv and landmark_relative.csv: rows at times, associated with steps (run-format.md).
    // `each(file, row, k, observer, other, z)` receives every associated row.
    auto read_timed = [&](const std::string& rel, const char* other_column, const auto& each) {
      const fs::path file = run.Path(rel);
      CsvReader r(file, {"t", "observer", other_column, "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
      long unassociated = 0, unknown_robot = 0, outside = 0;
      while (r.Next()) {
        const double t = r.Double(0);
        const long k = std::lround((t - run.t0) / run.dt);
        if (t < run.t0 - tol || t > run.t0 + K * run.dt + tol) { ++outside; continue; }  // another window's
        if (k < 0 || k > K || std::abs(t - run.t0 - static_cast<double>(k) * run.dt) > tol) { ++unassociated; continue; }
        const Measurement z = ReadMeasurementCells(r);
        if (!ids.count(r.Int(1))) { ++unknown_robot; continue; }
        if (!each(file, r, static_cast<int>(k), r.Int(1), r.Int(2), z)) ++unknown_robot;
      }
      if (unassociated)
        rep.warnings.push_back(rel + ": " + std::to_string(unassociated) + " measurement(s) more than " +
                               FormatDouble(tol) + " s from a step (dropped, counted)");
      if (talk && outside)
        log << "mrloc process: " << outside << " measurement(s) of " << rel << " outside this run's time span\n";
      if (unknown_robot)
        rep.warnings.push_back(rel + ": " + std::to_string(unknown_robot) + " measurement(s) of robots or landmarks not in the run");
    };
    if (!run.relative.empty()) {
      read_timed(run.relative, "target", [&](const fs::path& file, const CsvReader& r, int k, int i, int j, const Measurement& z) {
        if (!ids.count(j)) return false;
        if (i == j) throw InputError(file, r.line(), "observer and target are the same robot");
        set.inter_robot.push_back({k, i, j, z, r.line()});
        return true;
      });
    }
    if (!run.landmarks.empty()) {
      CsvReader r(run.Path(run.landmarks), {"landmark", "x", "y", "z"});
      while (r.Next())
        if (!set.landmarks.emplace(r.Int(0), Vec3(r.Double(1), r.Double(2), r.Double(3))).second)
          throw InputError(run.Path(run.landmarks), r.line(), "duplicate landmark " + std::to_string(r.Int(0)));
    }
    if (!run.landmark_relative.empty()) {
      read_timed(run.landmark_relative, "landmark",
                 [&](const fs::path& file, const CsvReader& r, int k, int i, int l, const Measurement& z) {
                   const auto it = set.landmarks.find(l);
                   if (it == set.landmarks.end()) return false;
                   if (!IsPointType(TypeOf(z)))
                     throw InputError(file, r.line(), "a landmark is a point: position, bearing or distance only");
                   set.landmark_rows.push_back({k, i, l, it->second, z, r.line()});
                   return true;
                 });
      std::stable_sort(set.landmark_rows.begin(), set.landmark_rows.end(),
                       [](const LandmarkRow& a, const LandmarkRow& b) { return a.k < b.k; });
    }
    std::stable_sort(set.inter_robot.begin(), set.inter_robot.end(),
                     [](const InterRobotRow& a, const InterRobotRow& b) { return a.k < b.k; });
    // Truth and the initial poses (Assumption 1: known at k = 0, from ground truth).
    PoseTable truth = ReadPoseTable(stages / "truth" / "truth.csv");
    for (const auto& rc : run.robots) {
      const auto it = truth.find(PoseId{rc.id, 0});
      if (it == truth.end())
        throw InputError(stages / "truth" / "truth.csv", 0,
                         "robot " + std::to_string(rc.id) + " has no ground truth at step 0, so its initial pose "
                         "(Assumption 1) is unknown");
      set.initial[rc.id] = it->second;
    }
    rep.truth_rows = static_cast<long>(truth.size());
    set.truth = truth;
    for (const auto& rc : run.robots) {
      bool seen = false;
      for (const auto& row : set.inter_robot) seen |= row.observer == rc.id || row.target == rc.id;
      if (!seen) rep.warnings.push_back("robot " + std::to_string(rc.id) + " is never seen and sees no one: no inter-robot measurements");
    }
    std::ostringstream meta;
    meta << "# mrloc process: measurement set of recorded run " << run.name << "\nrobots: " << run.robots.size()
         << "\nsteps: " << steps << "\ndt: " << FormatDouble(run.dt) << "\nt0: " << FormatDouble(run.t0)
         << "\nsource: " << run.dir.string() << "\n";
    set.meta_yaml = meta.str();
    rep.inter_robot_rows = static_cast<long>(set.inter_robot.size());
    rep.landmark_rows = static_cast<long>(set.landmark_rows.size());
    fs::create_directories(mdir);
    WriteMeasurementSetAtomic(rep.measurements, set);
    for (const auto& v : req.variants)
      if (v != "pose") WriteMeasurementSetAtomic(mdir / v, ApplyVariant(set, v));
    SaveWarnings(mdir, {rep.warnings.begin() + static_cast<long>(warnings_before), rep.warnings.end()});
    MarkDone(mdir, upstream.Hex());
    stage_done("measurement set and projections", false, timer);
  }
  {
    std::ostringstream y;
    y << "# mrloc process: the values in effect\nrun_dir: " << req.run_dir.string() << "\n" << RunConfigYaml(run)
      << "process:\n  estimators: [";
    for (size_t i = 0; i < req.estimators.size(); ++i) y << (i ? ", " : "") << req.estimators[i];
    y << "]\n  variants: [";
    for (size_t i = 0; i < req.variants.size(); ++i) y << (i ? ", " : "") << req.variants[i];
    y << "]\n  steps: " << steps << "\n";
    for (const auto& e : req.estimators) y << MakeEstimator(e, req.config).options_yaml;
    WriteFileAtomic(req.out / "process.yaml", y.str());
  }
  if (!req.estimate) return rep;

  // 6. Estimators: one that ignores inter-robot rows (dr) once, and on every landmark variant
  // if it uses landmarks; the others on every variant.
  struct Task {
    std::string variant, estimator;
    fs::path out;
  };
  std::vector<Task> tasks;
  for (const auto& e : req.estimators) {
    const EstimatorTraits traits = GetEstimator(e).traits;
    if (!traits.uses_inter_robot) tasks.push_back({"-", e, req.out / "estimates" / (e + ".csv")});
    for (const auto& v : req.variants)
      if (traits.uses_inter_robot || (traits.uses_landmarks && VariantUsesLandmarks(v)))
        tasks.push_back({v, e, req.out / "estimates" / (v + "_" + e + ".csv")});
  }
  {
    Timer timer;
    const fs::path dir = req.out / "estimates";
    fs::create_directories(dir);
    Fingerprint fp;
    fp.Add("estimates v1").Add(upstream.Hex());
    for (const auto& t : tasks) fp.Add(t.variant + "/" + t.estimator);
    if (req.config) fp.File(*req.config);
    const bool cached = UpToDate(dir, fp.Hex(), req.force);
    if (!cached) {
      std::atomic<size_t> next{0};
      std::exception_ptr error;
      std::mutex mu;
      auto work = [&] {
        for (;;) {
          const size_t i = next++;
          if (i >= tasks.size()) return;
          try {
            const Task& t = tasks[i];
            EstimateRequest er;
            er.meas_dir = t.variant == "-" || t.variant == "pose" ? rep.measurements : req.out / "measurements" / t.variant;
            er.estimator = t.estimator;
            er.out = t.out;
            er.config = req.config;
            er.landmarks = VariantUsesLandmarks(t.variant);
            RunEstimate(er, CommandIo{nullptr, false});
          } catch (...) {
            std::lock_guard<std::mutex> lock(mu);
            if (!error) error = std::current_exception();
          }
        }
      };
      std::vector<std::thread> threads;
      const int jobs = std::min<int>(WorkerThreads(req.jobs), static_cast<int>(tasks.size()));
      for (int j = 1; j < jobs; ++j) threads.emplace_back(work);
      work();
      for (auto& th : threads) th.join();
      if (error) std::rethrow_exception(error);
      MarkDone(dir, fp.Hex());
    }
    stage_done("estimators (" + std::to_string(tasks.size()) + " runs)", cached, timer);
  }

  // 7. Evaluation, report and the paths plot.
  {
    Timer timer;
    const PoseTable& truth = *set.truth;
    std::string errors = "variant,estimator,k,robot,ex,ey,ez,e_pos,e_rot\n";
    std::ostringstream md;
    md << "| estimate | measurements |";
    for (const auto& rc : run.robots) md << " robot " << rc.id << " final (m) | robot " << rc.id << " mean (m) |";
    md << "\n| --- | --- |";
    for (size_t i = 0; i < run.robots.size(); ++i) md << " ---: | ---: |";
    md << "\n";
    std::vector<PlotSeries> series;
    {
      PlotSeries s;
      s.label = "true";
      for (int k = 0; k <= K; ++k) {
        const auto it = truth.find(PoseId{req.plot_robot, k});
        if (it == truth.end()) continue;
        s.x.push_back(it->second.translation().x());
        s.y.push_back(it->second.translation().y());
      }
      series.push_back(s);
    }
    for (const auto& t : tasks) {
      const PoseTable est = ReadPoseTable(t.out);
      const auto errs = ComputeErrors(truth, est);
      std::map<int, std::pair<double, int>> mean;
      std::map<int, std::pair<int, double>> last;
      for (const auto& e : errs) {
        CsvLineWriter w(&errors);
        w.Str(t.variant == "-" ? "none" : t.variant).Str(t.estimator).Int(e.id.k).Int(e.id.robot);
        w.Double(e.e_t.x()).Double(e.e_t.y()).Double(e.e_t.z()).Double(e.e_t.norm()).Double(e.e_rot);
        w.End();
        mean[e.id.robot].first += e.e_t.norm();
        mean[e.id.robot].second += 1;
        if (!last.count(e.id.robot) || e.id.k >= last[e.id.robot].first) last[e.id.robot] = {e.id.k, e.e_t.norm()};
      }
      md << "| " << t.estimator << " | " << (t.variant == "-" ? "none" : t.variant) << " |";
      for (const auto& rc : run.robots) {
        char buf[64];
        if (last.count(rc.id))
          std::snprintf(buf, sizeof buf, " %.3f | %.3f |", last[rc.id].second, mean[rc.id].first / mean[rc.id].second);
        else
          std::snprintf(buf, sizeof buf, " – | – |");
        md << buf;
      }
      md << "\n";
      // Drawn: the non-cooperative baseline and the distributed estimates.
      const EstimatorTraits traits = GetEstimator(t.estimator).traits;
      if (!traits.uses_inter_robot || traits.distributed) {
        PlotSeries s;
        s.label = t.variant == "-" ? t.estimator : t.estimator + ", " + t.variant;
        for (int k = 0; k <= K; ++k) {
          const auto it = est.find(PoseId{req.plot_robot, k});
          if (it == est.end()) continue;
          s.x.push_back(it->second.translation().x());
          s.y.push_back(it->second.translation().y());
        }
        series.push_back(s);
      }
    }
    WriteFileAtomic(req.out / "errors.csv", errors);
    PlotOptions po;
    po.title = "robot " + std::to_string(req.plot_robot) + " in the world frame: " + run.name;
    po.x_label = "x (m)";
    po.y_label = "y (m)";
    WriteLinePlot(req.out / "paths.png", series, po);
    rep.markdown = md.str();
    std::ostringstream report;
    report << "# mrloc process: " << run.name << "\n\n"
           << "Run `" << req.run_dir.string() << "`: " << run.robots.size() << " robots, " << steps << " steps of "
           << FormatDouble(run.dt) << " s, " << rep.inter_robot_rows << " inter-robot measurements, "
           << (rep.landmark_rows ? std::to_string(rep.landmark_rows) + " landmark measurements, " : std::string())
           << rep.truth_rows << " ground-truth poses (" << NameOf(run.truth_source) << ").\n\n"
           << "Position errors against ground truth (final step and mean over steps):\n\n"
           << rep.markdown << "\n![paths of robot " << req.plot_robot << "](paths.png)\n\n";
    report << "## Warnings (" << rep.warnings.size() << ")\n\n";
    if (rep.warnings.empty()) report << "None.\n";
    for (const auto& w : rep.warnings) report << "- " << w << "\n";
    report << "\n## Stages\n\n";
    for (const auto& s : rep.stages) report << "- " << s.name << (s.cached ? " (cached)" : "") << "\n";
    report << "\nThe values in effect are in `process.yaml`; per-step errors in `errors.csv`.\n";
    WriteFileAtomic(req.out / "report.md", report.str());
    stage_done("evaluation and report", false, timer);
  }
  return rep;
}

}  // namespace mrloc
