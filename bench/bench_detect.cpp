// The detect stage's time per frame against the bare apriltag detector on the same rendered
// 640×480 frames (one tag, σ = 2 grey levels): the overhead of edge refinement, IPPE, the joint
// refinement and the covariance. And `mrloc detect` on a rendered recorded run with the cameras
// of configs/knuth2013/experiment.yaml (640×480 onboard, 1280×960 overhead), for apriltag's
// quad_decimate 1, 2 and 3: the time per frame, and the errors of the relative poses and of the
// overhead truth against the simulator's truth (median and 95th percentile).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "datasets/render/renderer.h"
#include "detect/apriltag.h"
#include "detect/target_pose.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/recorded_run.h"
#include "evaluate/bootstrap.h"
#include "pipeline/detect_command.h"
#include "pipeline/run.h"

namespace mrloc {
namespace {

struct Frames {
  PinholeCamera cam;
  TargetMap map;
  std::vector<cv::Mat> images;
  Frames() {
    cam.width = 640; cam.height = 480; cam.fx = cam.fy = 600; cam.cx = 319.5; cam.cy = 239.5;
    map.tags[4] = TagSpec{4, 2, 0.16, SE3()};
    map.robots[2].robot = 2;
    TagFamily family("tag36h11");
    Renderer r(cam);
    const Mat3 flip = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
    for (int i = 0; i < 16; ++i) {
      const SE3 T(SO3::FromMatrix(flip * Eigen::AngleAxisd(0.05 * i, Vec3::UnitY()).toRotationMatrix()),
                  Vec3(0.02 * (i % 5) - 0.04, 0.01 * (i % 3), 0.6 + 0.2 * i));
      ImageEffects fx;
      fx.noise_sigma = 2;
      fx.seed = static_cast<uint64_t>(i);
      images.push_back(r.Render(SE3(), {TagQuad(family, 4, 0.16, T)}, fx));
    }
  }
};
const Frames& GetFrames() { static const Frames f; return f; }

// Arg: quad_decimate.
DetectorOptions Decimated(const benchmark::State& state) {
  DetectorOptions o;
  o.decimate = static_cast<double>(state.range(0));
  return o;
}

void BM_BareApriltag(benchmark::State& state) {
  const Frames& f = GetFrames();
  AprilTagDetector det(Decimated(state));
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(det.Detect(f.images[i++ % f.images.size()]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BareApriltag)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_DetectStage(benchmark::State& state) {
  const Frames& f = GetFrames();
  AprilTagDetector det(Decimated(state));
  Undistorter und(f.cam);
  size_t i = 0;
  for (auto _ : state) {
    const cv::Mat& img = f.images[i++ % f.images.size()];
    std::vector<TagObservation> obs;
    for (const auto& d : det.Detect(img)) obs.push_back(ObserveTag(img, d, und, CornerRefineOptions{}));
    benchmark::DoNotOptimize(EstimateTargetPose(2, obs, f.map, und, TargetPoseOptions{}));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DetectStage)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// Only mrloc's part (the detections precomputed).
void BM_PoseOnly(benchmark::State& state) {
  const Frames& f = GetFrames();
  AprilTagDetector det(DetectorOptions{});
  Undistorter und(f.cam);
  std::vector<std::vector<TagDetection>> dets;
  for (const auto& im : f.images) dets.push_back(det.Detect(im));
  size_t i = 0;
  for (auto _ : state) {
    const size_t j = i++ % f.images.size();
    std::vector<TagObservation> obs;
    for (const auto& d : dets[j]) obs.push_back(ObserveTag(f.images[j], d, und, CornerRefineOptions{}));
    benchmark::DoNotOptimize(EstimateTargetPose(2, obs, f.map, und, TargetPoseOptions{}));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseOnly)->Unit(benchmark::kMicrosecond);


// The experiment's recorded run (101 steps), rendered once.
const std::filesystem::path& RenderedRun() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = std::filesystem::temp_directory_path() / "mrloc_bench_detect_run";
    std::filesystem::remove_all(d);
    RecordedRunOptions o = LoadRecordedRunOptions(std::filesystem::path(MRLOC_CONFIG_DIR) / "knuth2013/experiment.yaml");
    SimulateRecordedRun(o, 1, d);
    return d;
  }();
  return dir;
}

// Errors of `est` (k, robot) poses, or of relative poses T_{B_i B_j} from inter_robot.csv, against
// the simulator's truth: median and 95th percentile of position (mm) and rotation (deg).
void ErrorCounters(benchmark::State& state, const std::string& prefix, const std::vector<SE3>& est,
                   const std::vector<SE3>& truth) {
  std::vector<double> pos, rot;
  for (std::size_t i = 0; i < est.size(); ++i) {
    pos.push_back(1e3 * (est[i].translation() - truth[i].translation()).norm());
    rot.push_back(SO3::Distance(est[i].rotation(), truth[i].rotation()) * 180 / M_PI);
  }
  state.counters[prefix + "_pos_mm_median"] = Percentile(pos, 0.5);
  state.counters[prefix + "_pos_mm_p95"] = Percentile(pos, 0.95);
  state.counters[prefix + "_rot_deg_median"] = Percentile(rot, 0.5);
  state.counters[prefix + "_rot_deg_p95"] = Percentile(rot, 0.95);
}

// Arg: quad_decimate. One iteration detects both robots' onboard frames and every overhead frame,
// on one thread.
void BM_RecordedRunDetect(benchmark::State& state) {
  const std::filesystem::path run = RenderedRun();
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "mrloc_bench_detect_out";
  const PoseTable truth = ReadPoseTable(run / "sim/truth.csv");
  DetectRequest onboard[2], overhead;
  for (DetectRequest* d : {&onboard[0], &onboard[1], &overhead}) {
    d->targets = run / "calib/targets.yaml";
    d->dt = 0.2;
    d->jobs = 1;
    d->detector.decimate = static_cast<double>(state.range(0));
  }
  for (int i = 0; i < 2; ++i) {
    onboard[i].images_csv = run / ("robots/" + std::to_string(i + 1) + "/images.csv");
    onboard[i].camera = run / "calib/onboard_cam.yaml";
    onboard[i].observer = i + 1;
    onboard[i].out = out / ("onboard_" + std::to_string(i + 1));
  }
  overhead.images_csv = run / "overhead/images.csv";
  overhead.camera = run / "calib/overhead_cam.yaml";
  overhead.overhead = run / "calib/overhead.yaml";
  overhead.out = out / "overhead";
  long frames = 0;
  for (auto _ : state) {
    frames += RunDetect(onboard[0], {}).frames + RunDetect(onboard[1], {}).frames + RunDetect(overhead, {}).frames;
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  // Relative poses T_{B_i B_j} against T_0i⁻¹·T_0j, overhead poses against T_0i.
  std::vector<SE3> est, ref;
  for (const DetectRequest& d : onboard) {
    CsvReader rel(d.out / "inter_robot.csv", {"k", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz"});
    while (rel.Next()) {
      const int k = rel.Int(0);
      const Vec3 t(rel.Double(4), rel.Double(5), rel.Double(6));
      est.emplace_back(SO3::FromQuaternion(rel.Double(7), rel.Double(8), rel.Double(9), rel.Double(10)), t);
      ref.push_back(truth.at({rel.Int(1), k}).Inverse() * truth.at({rel.Int(2), k}));
    }
  }
  state.counters["relative_poses"] = static_cast<double>(est.size());
  ErrorCounters(state, "relative", est, ref);
  est.clear();
  ref.clear();
  for (const auto& [id, T] : ReadPoseTable(overhead.out / "truth.csv")) {
    est.push_back(T);
    ref.push_back(truth.at(id));
  }
  ErrorCounters(state, "overhead", est, ref);
}
BENCHMARK(BM_RecordedRunDetect)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace mrloc
