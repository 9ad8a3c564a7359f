// The detect stage's time per frame against the bare apriltag detector on the same rendered
// 640×480 frames (one tag, σ = 2 grey levels): the overhead of edge refinement, IPPE, the joint
// refinement and the covariance.
#include <benchmark/benchmark.h>

#include <random>

#include "datasets/render/renderer.h"
#include "detect/apriltag.h"
#include "detect/target_pose.h"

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

void BM_BareApriltag(benchmark::State& state) {
  const Frames& f = GetFrames();
  AprilTagDetector det(DetectorOptions{});
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(det.Detect(f.images[i++ % f.images.size()]));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BareApriltag)->Unit(benchmark::kMillisecond);

void BM_DetectStage(benchmark::State& state) {
  const Frames& f = GetFrames();
  AprilTagDetector det(DetectorOptions{});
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
BENCHMARK(BM_DetectStage)->Unit(benchmark::kMillisecond);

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

}  // namespace
}  // namespace mrloc
