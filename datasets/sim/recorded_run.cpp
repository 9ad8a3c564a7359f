#include "datasets/sim/recorded_run.h"

#include <cmath>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "calib/camera_io.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/render/renderer.h"
#include "detect/apriltag.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {

// Tag frame with z along `normal` (out of the face) and y along `up`.
SO3 Face(const Vec3& normal, const Vec3& up) {
  Mat3 R;
  R.col(2) = normal;
  R.col(1) = up;
  R.col(0) = up.cross(normal);
  return SO3::FromMatrix(R);
}

struct State {
  double x, y, th;
};


}  // namespace

void RecordedRunOptions::Validate() const {
  auto fail = [](const std::string& w) { throw UsageError("recorded_run: " + w); };
  if (robots < 2) fail("robots must be >= 2");
  if (!(duration > 0) || !(dt > 0) || dt > duration) fail("duration and dt must be positive, dt <= duration");
  if (!(speed >= 0) || !(spacing > 0.5)) fail("speed must be >= 0 and spacing > 0.5 m");
  if (!(wheel_radius > 0) || !(track_width > 0) || !(ticks_per_rev >= 1)) fail("wheel geometry must be positive");
  if (!(slip_k >= 0) || !(radius_error >= 0) || !(encoder_rate >= 1)) fail("encoder noise must be >= 0, rate >= 1 Hz");
  if (camera_width < 64 || camera_height < 48 || !(camera_f > 0)) fail("camera size or focal length");
  if (overhead_width < 64 || overhead_height < 48 || !(overhead_f > 0) || !(overhead_height_m > 1)) fail("overhead camera");
  if (overhead_every < 1) fail("overhead_every must be >= 1");
  if (!(drop_fraction >= 0) || drop_fraction >= 1) fail("drop_fraction must be in [0, 1)");
  if (jpeg_quality < 10 || jpeg_quality > 100) fail("jpeg_quality must be in [10, 100]");
  if (!(tag_size > 0) || !(top_tag_size > 0)) fail("tag sizes must be positive");
}

RecordedRunReport SimulateRecordedRun(const RecordedRunOptions& o, std::uint64_t seed, const fs::path& dir) {
  o.Validate();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 1);
  std::uniform_real_distribution<double> U(0, 1);
  const int R = o.robots;
  const int steps = static_cast<int>(std::floor(o.duration / o.dt + 1e-9)) + 1;
  const double t_end = (steps - 1) * o.dt;

  // Rig: cameras look sideways at the neighbouring line; box targets with 4 side tags and a top tag.
  TargetMap map;
  const double box = 0.3, face_h = 0.35, cam_h = 0.30;
  for (int r = 1; r <= R; ++r) {
    RobotRig rig;
    rig.robot = r;
    rig.has_camera = true;
    const bool left = r < R;  // the last robot looks right, the others left (toward robot r+1)
    Mat3 Rbc;
    if (left) Rbc << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    else Rbc << -1, 0, 0, 0, 0, -1, 0, -1, 0;
    rig.T_body_cam = SE3(SO3::FromMatrix(Rbc), Vec3(0.0, left ? 0.16 : -0.16, cam_h));
    rig.T_body_target = SE3(SO3(), Vec3(0, 0, face_h));
    map.robots[r] = rig;
    const Vec3 up = Vec3::UnitZ();
    const Vec3 normals[4] = {Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitX(), -Vec3::UnitY()};
    for (int f = 0; f < 4; ++f)
      map.tags[10 * r + f] = TagSpec{10 * r + f, r, o.tag_size, SE3(Face(normals[f], up), 0.5 * box * normals[f])};
    map.tags[10 * r + 4] = TagSpec{10 * r + 4, r, o.top_tag_size,
                                   SE3(Face(Vec3::UnitZ(), Vec3::UnitX()), Vec3(0, 0, 0.5 * box + 0.02))};
  }
  PinholeCamera cam;
  cam.name = "onboard";
  cam.width = o.camera_width;
  cam.height = o.camera_height;
  cam.fx = cam.fy = o.camera_f;
  cam.cx = (cam.width - 1) / 2.0;
  cam.cy = (cam.height - 1) / 2.0;
  PinholeCamera ocam;
  ocam.name = "overhead";
  ocam.width = o.overhead_width;
  ocam.height = o.overhead_height;
  ocam.fx = ocam.fy = o.overhead_f;
  ocam.cx = (ocam.width - 1) / 2.0;
  ocam.cy = (ocam.height - 1) / 2.0;
  const Mat3 down = (Mat3() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  const SE3 T_world_ocam(SO3::FromMatrix(down),
                         Vec3(0.5 * o.speed * t_end, 0.5 * (R - 1) * o.spacing, o.overhead_height_m));

  fs::create_directories(dir / "calib");
  fs::create_directories(dir / "sim");
  fs::create_directories(dir / "overhead" / "images");
  WriteCamera(dir / "calib" / "onboard_cam.yaml", cam);
  WriteCamera(dir / "calib" / "overhead_cam.yaml", ocam);
  WriteTargetMap(dir / "calib" / "targets.yaml", map);
  WriteOverhead(dir / "calib" / "overhead.yaml", OverheadCalibration{T_world_ocam, 0.0, {}, 0});

  // True motion at 200 Hz: unicycle with wandering speed and yaw rate.
  const double h = 0.005;
  const int n = static_cast<int>(std::ceil(t_end / h)) + 1;
  std::vector<std::vector<State>> truth(R + 1, std::vector<State>(n));
  std::vector<std::vector<double>> vel(R + 1, std::vector<double>(n)), yaw(R + 1, std::vector<double>(n));
  for (int r = 1; r <= R; ++r) {
    State s{0.0, (r - 1) * o.spacing, 0.0};
    double w = 0, dv = 0;
    const double tau = 2.0;  // s, OU time constant
    for (int i = 0; i < n; ++i) {
      truth[r][i] = s;
      w += -w * h / tau + o.yaw_rate_sigma * std::sqrt(2 * h / tau) * N(rng);
      dv += -dv * h / tau + o.speed_jitter * std::sqrt(2 * h / tau) * N(rng);
      const double v = o.speed * (1 + dv);
      vel[r][i] = v;
      yaw[r][i] = w;
      s.x += v * std::cos(s.th + 0.5 * w * h) * h;
      s.y += v * std::sin(s.th + 0.5 * w * h) * h;
      s.th += w * h;
    }
  }
  auto state_at = [&](int r, double t) {
    const double f = std::clamp(t / h, 0.0, static_cast<double>(n - 1));
    const int i = std::min(n - 2, static_cast<int>(f));
    const double a = f - i;
    const State& p = truth[r][i];
    const State& q = truth[r][i + 1];
    return State{p.x + a * (q.x - p.x), p.y + a * (q.y - p.y), p.th + a * (q.th - p.th)};
  };
  auto body = [&](int r, double t) {
    const State s = state_at(r, t);
    return SE3(SO3::FromAxisAngle(Vec3::UnitZ(), s.th), Vec3(s.x, s.y, 0));
  };

  // Exact truth at the steps.
  {
    std::string csv = "k,robot,x,y,z,qw,qx,qy,qz\n";
    for (int k = 0; k < steps; ++k)
      for (int r = 1; r <= R; ++r) csv += std::to_string(k) + "," + std::to_string(r) + "," + FormatPoseCells(body(r, k * o.dt)) + "\n";
    WriteFileAtomic(dir / "sim" / "truth.csv", csv);
  }

  RecordedRunReport rep;
  rep.steps = steps;
  TagFamily family("tag36h11");
  Renderer onboard(cam), overhead(ocam);
  const std::string ext = "." + std::string(NameOf(o.image_format));
  std::vector<int> params;
  if (o.image_format == ImageFormat::kJpg) params = {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality};
  auto floor_quad = [&] {
    return PlainQuad(o.speed * t_end + 8, (R - 1) * o.spacing + 8, 150,
                     SE3(SO3(), Vec3(0.5 * o.speed * t_end, 0.5 * (R - 1) * o.spacing, 0)));
  };
  for (int r = 1; r <= R; ++r) {
    const fs::path rdir = dir / "robots" / std::to_string(r);
    fs::create_directories(rdir / "images");
    // Encoders: true wheel travel from (v, ω), per-wheel radius error, per-interval slip, integer ticks.
    const double m_per_tick = 2 * M_PI * o.wheel_radius / o.ticks_per_rev;
    const double scale_l = 1 + o.radius_error * (U(rng) < 0.5 ? -1 : 1) * U(rng);
    const double scale_r = 1 + o.radius_error * (U(rng) < 0.5 ? -1 : 1) * U(rng);
    std::string odo = "t,left_ticks,right_ticks\n";
    double t = -0.05, travel_l = 0, travel_r = 0;
    int i_prev = 0;
    for (;;) {
      const int i = std::clamp(static_cast<int>(std::round(std::max(t, 0.0) / h)), 0, n - 1);
      for (int j = i_prev; j < i; ++j) {
        const double dl = (vel[r][j] - 0.5 * o.track_width * yaw[r][j]) * h;
        const double dr = (vel[r][j] + 0.5 * o.track_width * yaw[r][j]) * h;
        // Slip: independent, variance slip_k·|d| per wheel. The encoder reads wheel angle, so a
        // wheel `scale` times the configured radius reads travel/scale.
        travel_l += (dl + std::sqrt(o.slip_k * std::abs(dl)) * N(rng)) / scale_l;
        travel_r += (dr + std::sqrt(o.slip_k * std::abs(dr)) * N(rng)) / scale_r;
      }
      i_prev = i;
      CsvLineWriter w(&odo);
      w.Double(t).Int(std::lround(std::floor(travel_l / m_per_tick))).Int(std::lround(std::floor(travel_r / m_per_tick)));
      w.End();
      if (t > t_end + 0.05) break;
      t += (1.0 + 0.2 * (U(rng) - 0.5)) / o.encoder_rate;
    }
    WriteFileAtomic(rdir / "odometry.csv", odo);

    // Onboard images at the polling instants (±5 ms), some dropped.
    std::string list = "t,file\n";
    for (int k = 0; k < steps; ++k) {
      if (U(rng) < o.drop_fraction) continue;
      const double tk = k * o.dt + 0.005 * (2 * U(rng) - 1);
      std::vector<TexturedQuad> quads{floor_quad()};
      for (int q = 1; q <= R; ++q)
        if (q != r) AppendRobotTags(map, family, q, body(q, tk), &quads);
      ImageEffects fx;
      fx.background = 200;
      fx.noise_sigma = o.image_noise;
      fx.blur_sigma = o.image_blur;
      fx.seed = seed ^ (static_cast<uint64_t>(r) << 40) ^ static_cast<uint64_t>(k);
      const cv::Mat img = onboard.Render(body(r, tk) * map.robots[r].T_body_cam, quads, fx);
      char name[64];
      std::snprintf(name, sizeof name, "images/%05d%s", k, ext.c_str());
      if (!cv::imwrite((rdir / name).string(), img, params)) throw InputError(rdir / name, 0, "cannot write image");
      CsvLineWriter w(&list);
      w.Double(tk).Str(name);
      w.End();
      ++rep.onboard_images;
    }
    WriteFileAtomic(rdir / "images.csv", list);
  }
  // Overhead images.
  {
    std::string list = "t,file\n";
    for (int k = 0; k < steps; k += o.overhead_every) {
      const double tk = k * o.dt;
      std::vector<TexturedQuad> quads{floor_quad()};
      for (int q = 1; q <= R; ++q) AppendRobotTags(map, family, q, body(q, tk), &quads);
      ImageEffects fx;
      fx.background = 60;
      fx.noise_sigma = o.image_noise;
      fx.blur_sigma = o.image_blur;
      fx.seed = seed ^ 0xABCDEFull ^ static_cast<uint64_t>(k);
      const cv::Mat img = overhead.Render(T_world_ocam, quads, fx);
      char name[64];
      std::snprintf(name, sizeof name, "images/%05d%s", k, ext.c_str());
      if (!cv::imwrite((dir / "overhead" / name).string(), img, params))
        throw InputError(dir / "overhead" / name, 0, "cannot write image");
      CsvLineWriter w(&list);
      w.Double(tk).Str(name);
      w.End();
      ++rep.overhead_images;
    }
    WriteFileAtomic(dir / "overhead" / "images.csv", list);
  }

  // run.yaml
  std::ostringstream y;
  y << "# mrloc recorded run (docs/run-format.md), written by mrloc simulate (recorded_run).\n"
    << "run:\n"
    << "  dt: " << FormatDouble(o.dt) << "          # polling period, s\n"
    << "  t0: 0                # time of step 0, s\n"
    << "  steps: " << steps << "          # K + 1\n"
    << "  targets: calib/targets.yaml\n"
    << "ground_truth:\n"
    << "  source: overhead\n"
    << "  camera: calib/overhead_cam.yaml\n"
    << "  pose: calib/overhead.yaml\n"
    << "  images: overhead/images.csv\n"
    << "  body_z: 0\n"
    << "robots:\n";
  for (int r = 1; r <= R; ++r)
    y << "  - id: " << r << "\n"
      << "    camera: calib/onboard_cam.yaml\n"
      << "    images: robots/" << r << "/images.csv\n"
      << "    odometry: robots/" << r << "/odometry.csv\n"
      << "    odometry_type: ticks\n"
      << "    wheel_radius: " << FormatDouble(o.wheel_radius) << "   # m, as configured (the true radii differ)\n"
      << "    track_width: " << FormatDouble(o.track_width) << "\n"
      << "    ticks_per_rev: " << FormatDouble(o.ticks_per_rev) << "\n"
      << "    k_wheel: " << FormatDouble(std::max(1e-8, o.slip_k)) << "   # m²/m slip variance\n";
  WriteFileAtomic(dir / "run.yaml", y.str());
  return rep;
}

}  // namespace mrloc
