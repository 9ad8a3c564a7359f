#include "pipeline/detect_command.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include "calib/camera_io.h"
#include "datasets/io/csv.h"
#include "datasets/io/image_list.h"
#include "datasets/io/measurement_io.h"
#include "datasets/io/steps.h"
#include "estimate/common/error.h"
#include "pipeline/progress.h"
#include "pipeline/worker_pool.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {

struct FramePose {
  TargetPose target;   // onboard
  PlanarPose planar;   // overhead
  std::string resolution = "reprojection";
};

struct FrameResult {
  std::string status;  // ok | no_tags | missing | unreadable
  std::vector<TagDetection> detections;
  std::vector<TagObservation> observations;
  std::vector<FramePose> poses;
  long unknown = 0;
  long rejected = 0;
};

// What every frame is read against.
struct DetectSetup {
  bool overhead = false;
  PinholeCamera camera;
  TargetMap map;
  SE3 T_world_cam, T_body_cam;
  std::vector<int> robots;  // targets to look for
  double tolerance = 0;
};

DetectSetup Setup(const DetectRequest& req) {
  DetectSetup s;
  s.overhead = req.overhead.has_value();
  if (s.overhead == (req.observer > 0))
    throw UsageError("detect: give exactly one of --observer (onboard camera) and --overhead (overhead camera)");
  if (req.dt && !(*req.dt > 0)) throw UsageError("detect: --dt must be > 0");
  req.detector.Validate();
  req.refine.Validate();
  req.pose.Validate();
  req.overhead_options.Validate();
  s.tolerance = req.tolerance >= 0 ? req.tolerance : (req.dt ? *req.dt / 4 : 0);
  s.camera = ReadCamera(req.camera);
  s.map = ReadTargetMap(req.targets);
  if (s.map.family != req.detector.family)
    throw InputError(req.targets, 0, "family " + s.map.family + " differs from the detector's " + req.detector.family);
  if (s.overhead) {
    s.T_world_cam = ReadOverhead(*req.overhead).T_world_cam;
  } else {
    const RobotRig* rig = s.map.FindRobot(req.observer);
    if (!rig || !rig->has_camera)
      throw InputError(req.targets, 0, "robot " + std::to_string(req.observer) + " has no T_body_cam (observer)");
    s.T_body_cam = rig->T_body_cam;
  }
  for (const auto& [r, rig] : s.map.robots)
    if (s.overhead ? r != 0 : (r != req.observer && r != 0)) s.robots.push_back(r);
  return s;
}

// One frame: its tags, and the pose of each target robot seen.
FrameResult DetectFrame(const DetectRequest& req, const DetectSetup& s, const Undistorter& und,
                        AprilTagDetector& detector, const ImageListRow& row) {
  FrameResult fr;
  std::string why;
  const cv::Mat img = LoadGrey(row.path, &why);
  if (img.empty()) {
    fr.status = why;
    return fr;
  }
  if (img.cols != s.camera.width || img.rows != s.camera.height) {
    fr.status = "unreadable";  // wrong camera or a cropped frame
    return fr;
  }
  fr.detections = detector.Detect(img);
  fr.status = fr.detections.empty() ? "no_tags" : "ok";
  for (const auto& d : fr.detections) {
    if (!s.map.FindTag(d.id)) {
      ++fr.unknown;
      continue;
    }
    fr.observations.push_back(ObserveTag(img, d, und, req.refine));
  }
  for (int r : s.robots) {
    FramePose fp;
    if (s.overhead) {
      auto p = EstimatePlanarPose(r, fr.observations, s.map, und, s.T_world_cam, req.overhead_options);
      if (!p) continue;
      if (p->rms_px > req.overhead_options.max_rms_px) { ++fr.rejected; continue; }
      fp.planar = *p;
    } else {
      auto p = EstimateTargetPose(r, fr.observations, s.map, und, req.pose);
      if (!p) continue;
      if (p->rms_px > req.pose.max_rms_px) { ++fr.rejected; continue; }
      fp.target = *p;
    }
    fr.poses.push_back(fp);
  }
  return fr;
}

// Ambiguous onboard poses resolved by the previous accepted pose of the same target: forward,
// then backward (an ambiguous first sighting is resolved by the next one).
void ResolveTemporal(const DetectRequest& req, const std::vector<ImageListRow>& rows, const std::vector<size_t>& order,
                     std::vector<FrameResult>& results, DetectReport& rep) {
  for (int pass = 0; pass < 2; ++pass) {
    std::map<int, std::pair<double, SE3>> last;  // robot -> (t, accepted T_cam_target)
    for (size_t n = 0; n < order.size(); ++n) {
      const size_t i = pass == 0 ? order[n] : order[order.size() - 1 - n];
      for (FramePose& fp : results[i].poses) {
        TargetPose& p = fp.target;
        auto it = last.find(p.robot);
        if (p.ambiguous && it != last.end() && std::abs(rows[i].t - it->second.first) <= req.temporal_window_s &&
            ResolveByPrevious(&p, it->second.second, req.temporal_max_deg * M_PI / 180)) {
          fp.resolution = "temporal";
          ++rep.resolved_temporal;
        }
        if (p.ambiguous) fp.resolution = "ambiguous";
        else last[p.robot] = {rows[i].t, p.T_cam_target};
      }
    }
  }
}

void AppendCovariance(CsvLineWriter& w, const Eigen::MatrixXd& C) {
  for (int r = 0; r < C.rows(); ++r)
    for (int c = r; c < C.cols(); ++c) w.Double(C(r, c));
}

std::vector<std::string> CovarianceNames(const std::vector<std::string>& axes) {
  std::vector<std::string> names;
  for (size_t r = 0; r < axes.size(); ++r)
    for (size_t c = r; c < axes.size(); ++c) names.push_back("cov_" + axes[r] + "_" + axes[c]);
  return names;
}

std::string Header(std::vector<std::string> names, const std::vector<std::string>& extra = {}) {
  names.insert(names.end(), extra.begin(), extra.end());
  std::vector<std::string_view> v(names.begin(), names.end());
  return CsvHeaderLine(v);
}

// The four output files, built frame by frame in time order.
class DetectTables {
 public:
  DetectTables(const DetectRequest& req, const DetectSetup& s) : req_(req), s_(s) {
    const std::vector<std::string> axes6{"x", "y", "z", "rx", "ry", "rz"};
    frames_ = Header({"t", "file", "status", "tags", "unknown_tags", "poses", "rms_px", "ambiguous"});
    dets_ = Header({"t", "file", "tag", "robot", "hamming", "decision_margin", "refined", "u0", "v0", "u1", "v1", "u2",
                    "v2", "u3", "v3"});
    poses_ = s.overhead ? Header({"t", "k", "robot", "x", "y", "heading", "rms_px", "tags"},
                                 CovarianceNames({"x", "y", "heading"}))
                        : Header({"t", "k", "observer", "target", "x", "y", "z", "qw", "qx", "qy", "qz", "rms_px", "tags",
                                  "ambiguous", "resolution", "alt_rms_px"},
                                 CovarianceNames(axes6));
    steps_ = s.overhead ? Header({"k", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"})
                        : Header({"k", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"},
                                 CovarianceNames(axes6));
  }

  // Frame `row` associated with step k (< 0: none).
  void Add(const ImageListRow& row, long k, const FrameResult& fr, DetectReport& rep) {
    double rms_sum = 0;
    int amb = 0;
    for (const FramePose& fp : fr.poses) {
      ++rep.poses;
      if (k < 0) ++rep.unassociated;
      CsvLineWriter w(&poses_);
      w.Double(row.t);
      if (k >= 0) w.Int(k); else w.Empty();
      if (s_.overhead) {
        rms_sum += fp.planar.rms_px;
        AddPlanar(w, k, fp.planar, rep);
      } else {
        rms_sum += fp.target.rms_px;
        amb += fp.target.ambiguous;
        AddTarget(w, k, fp, rep);
      }
    }
    CsvLineWriter f(&frames_);
    f.Double(row.t).Str(row.file).Str(fr.status).Int(static_cast<long>(fr.detections.size())).Int(fr.unknown)
        .Int(static_cast<long>(fr.poses.size()));
    if (fr.poses.empty()) f.Empty(); else f.Double(rms_sum / static_cast<double>(fr.poses.size()));
    f.Int(amb).End();
    for (const TagDetection& t : fr.detections) {
      const TagSpec* spec = s_.map.FindTag(t.id);
      bool refined = false;
      for (const auto& o : fr.observations) if (o.id == t.id) refined = o.refined;
      CsvLineWriter w(&dets_);
      w.Double(row.t).Str(row.file).Int(t.id);
      if (spec) w.Int(spec->robot); else w.Empty();
      w.Int(t.hamming).Double(t.decision_margin).Int(refined ? 1 : 0);
      for (const auto& c : t.corners) w.Double(c.x()).Double(c.y());
      w.End();
    }
  }

  void Write(const fs::path& out) const {
    WriteFileAtomic(out / "frames.csv", frames_);
    WriteFileAtomic(out / "detections.csv", dets_);
    WriteFileAtomic(out / (s_.overhead ? "overhead_poses.csv" : "relative_poses.csv"), poses_);
    WriteFileAtomic(out / (s_.overhead ? "truth.csv" : "inter_robot.csv"), steps_);
  }

 private:
  // The first pose of (k, robot) goes to the step file; later ones are counted duplicates.
  bool FirstAtStep(long k, int robot, DetectReport& rep) {
    if (written_[{k, robot}]) {
      ++rep.duplicates;
      return false;
    }
    return written_[{k, robot}] = true;
  }

  void AddPlanar(CsvLineWriter& w, long k, const PlanarPose& p, DetectReport& rep) {
    w.Int(p.robot).Double(p.x).Double(p.y).Double(p.heading).Double(p.rms_px).Int(static_cast<long>(p.tag_ids.size()));
    AppendCovariance(w, p.covariance);
    w.End();
    if (k < 0 || !FirstAtStep(k, p.robot, rep)) return;
    CsvLineWriter s(&steps_);
    s.Int(k).Int(p.robot).Str(FormatPoseCells(p.T_world_body())).End();
  }

  void AddTarget(CsvLineWriter& w, long k, const FramePose& fp, DetectReport& rep) {
    const TargetPose& p = fp.target;
    const RelativePose rel = ComposeRelativePose(s_.T_body_cam, p, s_.map.FindRobot(p.robot)->T_body_target);
    if (p.ambiguous) ++rep.ambiguous;
    w.Int(req_.observer).Int(p.robot).Str(FormatPoseCells(rel.T_bi_bj));
    w.Double(p.rms_px).Int(static_cast<long>(p.tag_ids.size())).Int(p.ambiguous ? 1 : 0).Str(fp.resolution);
    if (p.has_alternative) w.Double(p.rms_alt_px); else w.Empty();
    AppendCovariance(w, rel.covariance);
    w.End();
    if (k < 0 || p.ambiguous || !FirstAtStep(k, p.robot, rep)) return;
    CsvLineWriter s(&steps_);
    s.Int(k).Int(req_.observer).Int(p.robot).Str("pose").Str(FormatPoseCells(rel.T_bi_bj)).Empty();
    AppendCovariance(s, rel.covariance);
    s.End();
  }

  const DetectRequest& req_;
  const DetectSetup& s_;
  std::string frames_, dets_, poses_, steps_;
  std::map<std::pair<long, int>, bool> written_;
};

// Counts and warnings of one frame.
void CountFrame(const DetectRequest& req, const DetectSetup& s, const ImageListRow& row, const FrameResult& fr,
                DetectReport& rep) {
  const std::string where = req.images_csv.string() + ":" + std::to_string(row.line) + ": " + row.file;
  if (fr.status == "missing") {
    ++rep.missing;
    rep.warnings.push_back(where + ": file not found");
  } else if (fr.status == "unreadable") {
    ++rep.unreadable;
    rep.warnings.push_back(where + ": not a readable " + std::to_string(s.camera.width) + "x" +
                           std::to_string(s.camera.height) + " image");
  } else {
    ++rep.frames_ok;
    if (fr.status == "no_tags") ++rep.no_tags;
  }
  rep.detections += static_cast<long>(fr.detections.size());
  rep.unknown_tags += fr.unknown;
  rep.rejected += fr.rejected;
  if (fr.unknown > 0)
    rep.warnings.push_back(row.file + ": " + std::to_string(fr.unknown) + " detection(s) of tags not in the target map");
}

// detect.yaml: the values in effect and the counts, beside the results.
std::string DetectYaml(const DetectRequest& req, double tolerance, int jobs, const DetectReport& rep) {
  std::ostringstream y;
  y.precision(17);
  y << "# mrloc detect: options in effect and counts (docs/detection.md)\n"
    << "images: " << req.images_csv.string() << "\ncamera: " << req.camera.string() << "\ntargets: "
    << req.targets.string() << "\n";
  if (req.overhead) y << "overhead: " << req.overhead->string() << "\n"; else y << "observer: " << req.observer << "\n";
  if (req.dt) y << "dt: " << *req.dt << "\nt0: " << req.t0 << "\ntolerance: " << tolerance << "\n";
  else y << "dt: null  # k = frame index\n";
  const auto& d = req.detector;
  y << "detector: {family: " << d.family << ", decimate: " << d.decimate << ", blur_sigma: " << d.blur_sigma
    << ", threads: " << d.threads << ", refine_edges: " << (d.refine_edges ? "true" : "false")
    << ", decode_sharpening: " << d.decode_sharpening << ", max_hamming: " << d.max_hamming
    << ", min_decision_margin: " << d.min_decision_margin << "}\n"
    << "corner_refinement: {enabled: " << (req.refine.enabled ? "true" : "false") << ", max_shift_px: "
    << req.refine.max_shift_px << ", min_contrast: " << req.refine.min_contrast << ", min_edge_points: "
    << req.refine.min_edge_points << "}\n"
    << "target_pose: {corner_sigma_px: " << req.pose.corner_sigma_px << ", min_edge_sigma_px: "
    << req.pose.min_edge_sigma_px << ", ambiguity_ratio: " << req.pose.ambiguity_ratio << ", ambiguity_floor_px: "
    << req.pose.ambiguity_floor_px << ", max_rms_px: " << req.pose.max_rms_px << ", max_iterations: "
    << req.pose.max_iterations << "}\n"
    << "overhead_pose: {body_z: " << req.overhead_options.body_z << ", max_rms_px: " << req.overhead_options.max_rms_px
    << "}\n"
    << "temporal: {max_deg: " << req.temporal_max_deg << ", window_s: " << req.temporal_window_s << "}\n"
    << "jobs: " << jobs << "\ncounts: {frames: " << rep.frames << ", frames_ok: " << rep.frames_ok
    << ", missing: " << rep.missing << ", unreadable: " << rep.unreadable << ", no_tags: " << rep.no_tags
    << ", detections: " << rep.detections << ", unknown_tags: " << rep.unknown_tags << ", poses: " << rep.poses
    << ", rejected: " << rep.rejected << ", ambiguous: " << rep.ambiguous << ", resolved_temporal: "
    << rep.resolved_temporal << ", unassociated: " << rep.unassociated << ", duplicates: " << rep.duplicates << "}\n";
  return y.str();
}

}  // namespace

DetectReport RunDetect(const DetectRequest& req, const CommandIo& io) {
  const DetectSetup s = Setup(req);
  const std::vector<ImageListRow> rows = ReadImageList(req.images_csv);
  const Undistorter und(s.camera);
  const long n = static_cast<long>(rows.size());
  const int jobs = PoolSize(req.jobs, n);
  std::vector<std::unique_ptr<AprilTagDetector>> detectors;
  for (int j = 0; j < jobs; ++j) detectors.push_back(std::make_unique<AprilTagDetector>(req.detector));
  std::vector<FrameResult> results(rows.size());
  {
    Progress progress("detect", n, io.log ? *io.log : std::cerr, io.terminal, io.log == nullptr);
    ParallelFor(n, jobs, OnError::kStop,
                [&](long i, int worker) { results[i] = DetectFrame(req, s, und, *detectors[worker], rows[i]); },
                {[&](long done) { progress.Update(done); }, {}});
    progress.Finish();
  }

  DetectReport rep;
  rep.frames = n;
  std::vector<size_t> order(rows.size());  // time order
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return rows[a].t < rows[b].t; });
  if (!s.overhead) ResolveTemporal(req, rows, order, results, rep);

  DetectTables tables(req, s);
  const StepClock clock{req.t0, req.dt.value_or(1.0), s.tolerance};
  for (size_t i : order) {
    CountFrame(req, s, rows[i], results[i], rep);
    const long k = req.dt ? clock.StepOf(rows[i].t).value_or(-1) : static_cast<long>(i);
    tables.Add(rows[i], k, results[i], rep);
  }
  if (rep.unassociated > 0)
    rep.warnings.push_back(std::to_string(rep.unassociated) + " pose(s) more than " + FormatFixed(s.tolerance, 3) +
                           " s from a step (kept in the poses file, not in the step file)");
  fs::create_directories(req.out);
  tables.Write(req.out);
  WriteFileAtomic(req.out / "detect.yaml", DetectYaml(req, s.tolerance, jobs, rep));
  return rep;
}

}  // namespace mrloc
