// Over 400 lines: mrloc detect (onboard and overhead) and both calibrate commands share their
// image loading and reporting here; it is to be split by command with the process stages (issue 12).
#include "pipeline/image_stages.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "calib/camera_io.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"
#include "pipeline/progress.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {


// Reads an image as 8-bit grey; empty on failure with the reason in *why.
cv::Mat LoadGrey(const fs::path& p, std::string* why) {
  std::error_code ec;
  if (!fs::exists(p, ec)) { *why = "missing"; return {}; }
  cv::Mat im;
  try {
    im = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    im.release();
  }
  if (im.empty()) *why = "unreadable";
  return im;
}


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

// Runs `work(i, worker)` for i in [0, n) on `jobs` threads, updating `progress`.
template <class Work>
void ParallelFor(long n, int jobs, Progress& progress, Work work) {
  std::atomic<long> next{0}, done{0};
  std::mutex mu;
  std::exception_ptr error;
  auto run = [&](int worker) {
    for (;;) {
      const long i = next++;
      if (i >= n) return;
      try {
        work(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        next = n;
        return;
      }
      const long d = ++done;
      if (worker == 0 || d == n) {
        std::lock_guard<std::mutex> lock(mu);
        progress.Update(d);
      }
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < jobs; ++w) threads.emplace_back(run, w);
  run(0);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  progress.Update(done);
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


std::string Fixed(double v, int digits) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

}  // namespace

std::vector<ImageListRow> ReadImageList(const fs::path& csv) {
  CsvReader r(csv, {"t", "file"});
  std::vector<ImageListRow> rows;
  while (r.Next()) {
    ImageListRow row;
    row.t = r.Double(0);
    if (!std::isfinite(row.t)) throw InputError(csv, r.line(), "t must be finite");
    row.file = std::string(r.Str(1));
    if (row.file.empty()) throw InputError(csv, r.line(), "empty file name");
    row.path = fs::path(row.file).is_absolute() ? fs::path(row.file) : csv.parent_path() / row.file;
    row.line = r.line();
    rows.push_back(row);
  }
  return rows;
}

DetectReport RunDetect(const DetectRequest& req, const CommandIo& io) {
  const bool overhead_mode = req.overhead.has_value();
  if (overhead_mode == (req.observer > 0))
    throw UsageError("detect: give exactly one of --observer (onboard camera) and --overhead (overhead camera)");
  if (req.dt && !(*req.dt > 0)) throw UsageError("detect: --dt must be > 0");
  req.detector.Validate();
  req.refine.Validate();
  req.pose.Validate();
  req.overhead_options.Validate();
  const double tolerance = req.tolerance >= 0 ? req.tolerance : (req.dt ? *req.dt / 4 : 0);

  const PinholeCamera camera = ReadCamera(req.camera);
  const TargetMap map = ReadTargetMap(req.targets);
  if (map.family != req.detector.family)
    throw InputError(req.targets, 0, "family " + map.family + " differs from the detector's " + req.detector.family);
  SE3 T_world_cam, T_body_cam;
  if (overhead_mode) {
    T_world_cam = ReadOverhead(*req.overhead).T_world_cam;
  } else {
    const RobotRig* rig = map.FindRobot(req.observer);
    if (!rig || !rig->has_camera)
      throw InputError(req.targets, 0, "robot " + std::to_string(req.observer) + " has no T_body_cam (observer)");
    T_body_cam = rig->T_body_cam;
  }
  const std::vector<ImageListRow> rows = ReadImageList(req.images_csv);
  const Undistorter und(camera);
  std::vector<int> robots;  // targets to look for
  for (const auto& [r, rig] : map.robots)
    if (overhead_mode ? r != 0 : (r != req.observer && r != 0)) robots.push_back(r);

  const int jobs = static_cast<int>(std::min<long>(WorkerThreads(req.jobs), std::max<long>(1, static_cast<long>(rows.size()))));
  std::vector<std::unique_ptr<AprilTagDetector>> detectors;
  for (int j = 0; j < jobs; ++j) detectors.push_back(std::make_unique<AprilTagDetector>(req.detector));
  std::vector<FrameResult> results(rows.size());
  std::ostream& log = io.log ? *io.log : std::cerr;
  {
    Progress progress("detect", static_cast<long>(rows.size()), log, io.terminal, io.log == nullptr);
    ParallelFor(static_cast<long>(rows.size()), jobs, progress, [&](long i, int worker) {
      FrameResult& fr = results[i];
      std::string why;
      const cv::Mat img = LoadGrey(rows[i].path, &why);
      if (img.empty()) { fr.status = why; return; }
      if (img.cols != camera.width || img.rows != camera.height) {
        fr.status = "unreadable";  // wrong camera or a cropped frame
        return;
      }
      fr.detections = detectors[worker]->Detect(img);
      fr.status = fr.detections.empty() ? "no_tags" : "ok";
      for (const auto& d : fr.detections) {
        if (!map.FindTag(d.id)) { ++fr.unknown; continue; }
        fr.observations.push_back(ObserveTag(img, d, und, req.refine));
      }
      for (int r : robots) {
        FramePose fp;
        if (overhead_mode) {
          auto p = EstimatePlanarPose(r, fr.observations, map, und, T_world_cam, req.overhead_options);
          if (!p) continue;
          if (p->rms_px > req.overhead_options.max_rms_px) { ++fr.rejected; continue; }
          fp.planar = *p;
        } else {
          auto p = EstimateTargetPose(r, fr.observations, map, und, req.pose);
          if (!p) continue;
          if (p->rms_px > req.pose.max_rms_px) { ++fr.rejected; continue; }
          fp.target = *p;
        }
        fr.poses.push_back(fp);
      }
    });
    progress.Finish();
  }

  DetectReport rep;
  rep.frames = static_cast<long>(rows.size());
  // Temporal consistency, in time order per target.
  std::vector<size_t> order(rows.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return rows[a].t < rows[b].t; });
  // Forward, then backward (an ambiguous first sighting is resolved by the next one).
  if (!overhead_mode) {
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

  // Outputs.
  fs::create_directories(req.out);
  std::string frames = Header({"t", "file", "status", "tags", "unknown_tags", "poses", "rms_px", "ambiguous"});
  std::string dets = Header({"t", "file", "tag", "robot", "hamming", "decision_margin", "refined", "u0", "v0", "u1",
                             "v1", "u2", "v2", "u3", "v3"});
  const std::vector<std::string> axes6{"x", "y", "z", "rx", "ry", "rz"};
  std::string poses = overhead_mode
                          ? Header({"t", "k", "robot", "x", "y", "heading", "rms_px", "tags"}, CovarianceNames({"x", "y", "heading"}))
                          : Header({"t", "k", "observer", "target", "x", "y", "z", "qw", "qx", "qy", "qz", "rms_px", "tags",
                                    "ambiguous", "resolution", "alt_rms_px"}, CovarianceNames(axes6));
  std::string steps = overhead_mode
                          ? Header({"k", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"})
                          : Header({"k", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"},
                                   CovarianceNames(axes6));
  std::map<std::pair<long, int>, bool> written;
  for (size_t i : order) {
    const ImageListRow& row = rows[i];
    FrameResult& fr = results[i];
    if (fr.status == "missing") {
      ++rep.missing;
      rep.warnings.push_back(req.images_csv.string() + ":" + std::to_string(row.line) + ": " + row.file + ": file not found");
    } else if (fr.status == "unreadable") {
      ++rep.unreadable;
      rep.warnings.push_back(req.images_csv.string() + ":" + std::to_string(row.line) + ": " + row.file +
                             ": not a readable " + std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                             " image");
    } else {
      ++rep.frames_ok;
      if (fr.status == "no_tags") ++rep.no_tags;
    }
    rep.detections += static_cast<long>(fr.detections.size());
    rep.unknown_tags += fr.unknown;
    rep.rejected += fr.rejected;
    if (fr.unknown > 0)
      rep.warnings.push_back(row.file + ": " + std::to_string(fr.unknown) + " detection(s) of tags not in the target map");
    // Step association.
    long k = -1;
    if (req.dt) {
      const double s = (row.t - req.t0) / *req.dt;
      const long kk = std::lround(s);
      if (kk >= 0 && std::abs(row.t - req.t0 - static_cast<double>(kk) * *req.dt) <= tolerance) k = kk;
    } else {
      k = static_cast<long>(&row - rows.data());
    }
    double rms_sum = 0;
    int amb = 0;
    for (const FramePose& fp : fr.poses) {
      ++rep.poses;
      if (k < 0) ++rep.unassociated;
      CsvLineWriter w(&poses);
      w.Double(row.t);
      if (k >= 0) w.Int(k); else w.Empty();
      if (overhead_mode) {
        const PlanarPose& p = fp.planar;
        rms_sum += p.rms_px;
        w.Int(p.robot).Double(p.x).Double(p.y).Double(p.heading).Double(p.rms_px).Int(static_cast<long>(p.tag_ids.size()));
        AppendCovariance(w, p.covariance);
        w.End();
        if (k >= 0) {
          if (written[{k, p.robot}]) { ++rep.duplicates; continue; }
          written[{k, p.robot}] = true;
          CsvLineWriter s(&steps);
          s.Int(k).Int(p.robot);
          s.Str(FormatPoseCells(p.T_world_body()));
          s.End();
        }
      } else {
        const TargetPose& p = fp.target;
        const RobotRig* rig = map.FindRobot(p.robot);
        const RelativePose rel = ComposeRelativePose(T_body_cam, p, rig->T_body_target);
        rms_sum += p.rms_px;
        amb += p.ambiguous;
        if (p.ambiguous) ++rep.ambiguous;
        w.Int(req.observer).Int(p.robot);
        w.Str(FormatPoseCells(rel.T_bi_bj));
        w.Double(p.rms_px).Int(static_cast<long>(p.tag_ids.size())).Int(p.ambiguous ? 1 : 0).Str(fp.resolution);
        if (p.has_alternative) w.Double(p.rms_alt_px); else w.Empty();
        AppendCovariance(w, rel.covariance);
        w.End();
        if (k >= 0 && !p.ambiguous) {
          if (written[{k, p.robot}]) { ++rep.duplicates; continue; }
          written[{k, p.robot}] = true;
          CsvLineWriter s(&steps);
          s.Int(k).Int(req.observer).Int(p.robot).Str("pose");
          s.Str(FormatPoseCells(rel.T_bi_bj));
          s.Empty();
          AppendCovariance(s, rel.covariance);
          s.End();
        }
      }
    }
    CsvLineWriter f(&frames);
    f.Double(row.t).Str(row.file).Str(fr.status).Int(static_cast<long>(fr.detections.size())).Int(fr.unknown)
        .Int(static_cast<long>(fr.poses.size()));
    if (fr.poses.empty()) f.Empty(); else f.Double(rms_sum / static_cast<double>(fr.poses.size()));
    f.Int(amb).End();
    for (size_t d = 0; d < fr.detections.size(); ++d) {
      const TagDetection& t = fr.detections[d];
      const TagSpec* spec = map.FindTag(t.id);
      bool refined = false;
      for (const auto& o : fr.observations) if (o.id == t.id) refined = o.refined;
      CsvLineWriter w(&dets);
      w.Double(row.t).Str(row.file).Int(t.id);
      if (spec) w.Int(spec->robot); else w.Empty();
      w.Int(t.hamming).Double(t.decision_margin).Int(refined ? 1 : 0);
      for (const auto& c : t.corners) w.Double(c.x()).Double(c.y());
      w.End();
    }
  }
  if (rep.unassociated > 0)
    rep.warnings.push_back(std::to_string(rep.unassociated) + " pose(s) more than " + Fixed(tolerance, 3) +
                           " s from a step (kept in the poses file, not in the step file)");
  WriteFileAtomic(req.out / "frames.csv", frames);
  WriteFileAtomic(req.out / "detections.csv", dets);
  WriteFileAtomic(req.out / (overhead_mode ? "overhead_poses.csv" : "relative_poses.csv"), poses);
  WriteFileAtomic(req.out / (overhead_mode ? "truth.csv" : "inter_robot.csv"), steps);

  // The values in effect and the counts, beside the results.
  std::ostringstream y;
  y.precision(17);
  y << "# mrloc detect: options in effect and counts (docs/detection.md)\n"
    << "images: " << req.images_csv.string() << "\ncamera: " << req.camera.string() << "\ntargets: "
    << req.targets.string() << "\n";
  if (overhead_mode) y << "overhead: " << req.overhead->string() << "\n"; else y << "observer: " << req.observer << "\n";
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
    << req.pose.min_edge_sigma_px << ", ambiguity_ratio: " << req.pose.ambiguity_ratio << ", ambiguity_floor_px: " << req.pose.ambiguity_floor_px << ", max_rms_px: "
    << req.pose.max_rms_px << ", max_iterations: " << req.pose.max_iterations << "}\n"
    << "overhead_pose: {body_z: " << req.overhead_options.body_z << ", max_rms_px: " << req.overhead_options.max_rms_px
    << "}\n"
    << "temporal: {max_deg: " << req.temporal_max_deg << ", window_s: " << req.temporal_window_s << "}\n"
    << "jobs: " << jobs << "\ncounts: {frames: " << rep.frames << ", frames_ok: " << rep.frames_ok
    << ", missing: " << rep.missing << ", unreadable: " << rep.unreadable << ", no_tags: " << rep.no_tags
    << ", detections: " << rep.detections << ", unknown_tags: " << rep.unknown_tags << ", poses: " << rep.poses
    << ", rejected: " << rep.rejected << ", ambiguous: " << rep.ambiguous << ", resolved_temporal: "
    << rep.resolved_temporal << ", unassociated: " << rep.unassociated << ", duplicates: " << rep.duplicates << "}\n";
  WriteFileAtomic(req.out / "detect.yaml", y.str());
  return rep;
}

IntrinsicsResult RunCalibrateIntrinsics(const CalibrateIntrinsicsRequest& req, const CommandIo& io) {
  req.options.Validate();
  if (req.images.empty()) throw UsageError("calibrate intrinsics: no images");
  std::vector<CalibrationView> views(req.images.size());
  std::ostream& log = io.log ? *io.log : std::cerr;
  {
    Progress progress("load", static_cast<long>(req.images.size()), log, io.terminal, io.log == nullptr);
    for (size_t i = 0; i < req.images.size(); ++i) {
      std::string why;
      views[i].name = req.images[i].string();
      views[i].image = LoadGrey(req.images[i], &why);
      progress.Update(static_cast<long>(i + 1));
    }
    progress.Finish();
  }
  IntrinsicsResult r;
  try {
    r = CalibrateIntrinsics(views, req.options);
  } catch (const CalibrationFailed& e) {
    log << ViewTable(e.views());  // each view's reason, before the one-line error
    throw;
  }
  CameraFileExtras x;
  x.rms_px = r.rms_px;
  x.board = req.options.board.ToString();
  for (const auto& v : r.views) {
    if (v.used) { x.view_names.push_back(v.name); x.view_rms_px.push_back(v.rms_px); }
    else x.rejected.push_back(v.name + ": " + v.rejection);
  }
  WriteCamera(req.out, r.camera, x);
  return r;
}

CalibrateOverheadReport RunCalibrateOverhead(const CalibrateOverheadRequest& req, const CommandIo&) {
  req.detector.Validate();
  req.pose.Validate();
  if (req.images.empty()) throw UsageError("calibrate overhead: no images");
  const PinholeCamera camera = ReadCamera(req.camera);
  const TargetMap map = ReadTargetMap(req.targets);
  if (map.TagsOf(0).empty())
    throw InputError(req.targets, 0, "no floor tags: list them under robot 0 with T_target_tag = T_world_tag");
  const Undistorter und(camera);
  AprilTagDetector det(req.detector);
  std::vector<TagObservation> all;
  CalibrateOverheadReport rep;
  for (const auto& p : req.images) {
    std::string why;
    const cv::Mat img = LoadGrey(p, &why);
    if (img.empty()) throw InputError(p, 0, "overhead image is " + why);
    if (img.cols != camera.width || img.rows != camera.height)
      throw InputError(p, 0, "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", the camera " +
                       std::to_string(camera.width) + "x" + std::to_string(camera.height));
    int floor_tags = 0;
    for (const auto& d : det.Detect(img)) {
      const TagSpec* s = map.FindTag(d.id);
      if (!s || s->robot != 0) continue;
      all.push_back(ObserveTag(img, d, und, CornerRefineOptions{}));
      ++floor_tags;
    }
    if (floor_tags > 0) ++rep.images_used;
  }
  const auto pose = EstimateTargetPose(0, all, map, und, req.pose);
  if (!pose) throw InputError("calibrate overhead: no floor tag (robot 0 in " + req.targets.string() + ") was detected");
  if (pose->rms_px > req.pose.max_rms_px)
    throw InputError("calibrate overhead: floor-tag fit RMS " + Fixed(pose->rms_px, 3) + " px exceeds " +
                     Fixed(req.pose.max_rms_px, 3) + " px (wrong floor positions or camera?)");
  rep.T_world_cam = pose->T_cam_target.Inverse();
  rep.rms_px = pose->rms_px;
  rep.tag_ids = pose->tag_ids;
  std::sort(rep.tag_ids.begin(), rep.tag_ids.end());
  rep.tag_ids.erase(std::unique(rep.tag_ids.begin(), rep.tag_ids.end()), rep.tag_ids.end());
  OverheadCalibration c{rep.T_world_cam, rep.rms_px, rep.tag_ids, rep.images_used};
  WriteOverhead(req.out, c);
  return rep;
}

}  // namespace mrloc
