#include "datasets/sim/recorded_run.h"

#include <algorithm>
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


// An ideal camera: no distortion, square pixels, principal point at the image centre.
PinholeCamera CentredCamera(const std::string& name, int width, int height, double f) {
  PinholeCamera cam;
  cam.name = name;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = f;
  cam.cx = (width - 1) / 2.0;
  cam.cy = (height - 1) / 2.0;
  return cam;
}

// Cameras look sideways at the neighbouring line; box targets with 4 side tags and a top tag.
TargetMap RigOf(const RecordedRunOptions& o) {
  TargetMap map;
  const double box = 0.3, face_h = 0.35, cam_h = 0.30;
  const int R = o.robots;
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
  return map;
}

// One random stream for the whole run, drawn in a fixed order, so a seed gives one run.
struct Draws {
  explicit Draws(std::uint64_t seed) : rng(seed) {}
  double N() { return n(rng); }
  double U() { return u(rng); }
  std::mt19937_64 rng;
  std::normal_distribution<double> n{0, 1};
  std::uniform_real_distribution<double> u{0, 1};
};

// True motion at 200 Hz: unicycle with wandering speed and yaw rate (OU processes).
class TrueMotion {
 public:
  TrueMotion(const RecordedRunOptions& o, double t_end, Draws& d)
      : n_(static_cast<int>(std::ceil(t_end / h)) + 1),
        truth_(o.robots + 1, std::vector<State>(n_)),
        vel_(o.robots + 1, std::vector<double>(n_)),
        yaw_(o.robots + 1, std::vector<double>(n_)) {
    for (int r = 1; r <= o.robots; ++r) {
      State s{0.0, (r - 1) * o.spacing, 0.0};
      double w = 0, dv = 0;
      const double tau = 2.0;  // s, OU time constant
      for (int i = 0; i < n_; ++i) {
        truth_[r][i] = s;
        w += -w * h / tau + o.yaw_rate_sigma * std::sqrt(2 * h / tau) * d.N();
        dv += -dv * h / tau + o.speed_jitter * std::sqrt(2 * h / tau) * d.N();
        const double v = o.speed * (1 + dv);
        vel_[r][i] = v;
        yaw_[r][i] = w;
        s.x += v * std::cos(s.th + 0.5 * w * h) * h;
        s.y += v * std::sin(s.th + 0.5 * w * h) * h;
        s.th += w * h;
      }
    }
  }
  static constexpr double h = 0.005;  // s
  int samples() const { return n_; }
  double v(int r, int i) const { return vel_[r][i]; }
  double w(int r, int i) const { return yaw_[r][i]; }
  // T_world_body of robot r at time t, linear between samples.
  SE3 Body(int r, double t) const {
    const double f = std::clamp(t / h, 0.0, static_cast<double>(n_ - 1));
    const int i = std::min(n_ - 2, static_cast<int>(f));
    const double a = f - i;
    const State& p = truth_[r][i];
    const State& q = truth_[r][i + 1];
    const State s{p.x + a * (q.x - p.x), p.y + a * (q.y - p.y), p.th + a * (q.th - p.th)};
    return SE3(SO3::FromAxisAngle(Vec3::UnitZ(), s.th), Vec3(s.x, s.y, 0));
  }

 private:
  int n_;
  std::vector<std::vector<State>> truth_;
  std::vector<std::vector<double>> vel_, yaw_;
};

// Encoders of robot r: true wheel travel from (v, ω), per-wheel radius error, per-interval slip,
// integer ticks, at a jittered encoder rate.
std::string EncoderTicks(const RecordedRunOptions& o, const TrueMotion& m, int r, double t_end, Draws& d) {
  const double h = TrueMotion::h;
  const double m_per_tick = 2 * M_PI * o.wheel_radius / o.ticks_per_rev;
  // Each wheel's error: a sign, then a magnitude, drawn in that order on every compiler.
  auto wheel_scale = [&] {
    const double sign = d.U() < 0.5 ? -1 : 1;
    return 1 + o.radius_error * sign * d.U();
  };
  const double scale_l = wheel_scale();
  const double scale_r = wheel_scale();
  std::string odo = "t,left_ticks,right_ticks\n";
  double t = -0.05, travel_l = 0, travel_r = 0;
  int i_prev = 0;
  for (;;) {
    const int i = std::clamp(static_cast<int>(std::round(std::max(t, 0.0) / h)), 0, m.samples() - 1);
    for (int j = i_prev; j < i; ++j) {
      const double dl = (m.v(r, j) - 0.5 * o.track_width * m.w(r, j)) * h;
      const double dr = (m.v(r, j) + 0.5 * o.track_width * m.w(r, j)) * h;
      // Slip: independent, variance slip_k·|d| per wheel. The encoder reads wheel angle, so a
      // wheel `scale` times the configured radius reads travel/scale.
      travel_l += (dl + std::sqrt(o.slip_k * std::abs(dl)) * d.N()) / scale_l;
      travel_r += (dr + std::sqrt(o.slip_k * std::abs(dr)) * d.N()) / scale_r;
    }
    i_prev = i;
    CsvLineWriter w(&odo);
    w.Double(t).Int(std::lround(std::floor(travel_l / m_per_tick))).Int(std::lround(std::floor(travel_r / m_per_tick)));
    w.End();
    if (t > t_end + 0.05) break;
    t += (1.0 + 0.2 * (d.U() - 0.5)) / o.encoder_rate;
  }
  return odo;
}

// Renders one frame and appends it to the image list `list` as images/KKKKK.EXT under `folder`.
class ImageWriter {
 public:
  ImageWriter(const RecordedRunOptions& o, const PinholeCamera& cam, double t_end)
      : o_(o), renderer_(cam), ext_("." + std::string(NameOf(o.image_format))),
        floor_(PlainQuad(o.speed * t_end + 8, (o.robots - 1) * o.spacing + 8, 150,
                         SE3(SO3(), Vec3(0.5 * o.speed * t_end, 0.5 * (o.robots - 1) * o.spacing, 0)))) {
    if (o.image_format == ImageFormat::kJpg) params_ = {cv::IMWRITE_JPEG_QUALITY, o.jpeg_quality};
  }
  // The floor and every robot's tags but `skip`'s, seen from T_world_cam at time t.
  void Write(const fs::path& folder, int k, double t, const SE3& T_world_cam, const TargetMap& map,
             const TrueMotion& motion, int skip, int background, std::uint64_t seed, std::string* list) {
    std::vector<TexturedQuad> quads{floor_};
    for (int q = 1; q <= o_.robots; ++q)
      if (q != skip) AppendRobotTags(map, family_, q, motion.Body(q, t), &quads);
    ImageEffects fx;
    fx.background = background;
    fx.noise_sigma = o_.image_noise;
    fx.blur_sigma = o_.image_blur;
    fx.seed = seed;
    const cv::Mat img = renderer_.Render(T_world_cam, quads, fx);
    char name[64];
    std::snprintf(name, sizeof name, "images/%05d%s", k, ext_.c_str());
    if (!cv::imwrite((folder / name).string(), img, params_)) throw InputError(folder / name, 0, "cannot write image");
    CsvLineWriter w(list);
    w.Double(t).Str(name);
    w.End();
  }

 private:
  const RecordedRunOptions& o_;
  Renderer renderer_;
  TagFamily family_{"tag36h11"};
  std::string ext_;
  TexturedQuad floor_;
  std::vector<int> params_;
};

std::string RunYaml(const RecordedRunOptions& o, int steps) {
  std::ostringstream y;
  y << "# mrloc recorded run (docs/run-format.md), written by mrloc simulate (recorded_run).\n"
    << "run:\n"
    << "  dt: " << FormatDouble(o.dt) << "          # polling period, s\n"
    << "  t0: 0                # time of step 0, s\n"
    << "  steps: " << steps << "          # K + 1\n"
    << "  targets: calib/targets.yaml\n"
    << "  detect_decimate: " << FormatDouble(o.detect_decimate) << "   # apriltag quad_decimate of every camera\n"
    << "ground_truth:\n"
    << "  source: overhead\n"
    << "  camera: calib/overhead_cam.yaml\n"
    << "  pose: calib/overhead.yaml\n"
    << "  images: overhead/images.csv\n"
    << "  body_z: 0\n"
    << "robots:\n";
  for (int r = 1; r <= o.robots; ++r)
    y << "  - id: " << r << "\n"
      << "    camera: calib/onboard_cam.yaml\n"
      << "    images: robots/" << r << "/images.csv\n"
      << "    odometry: robots/" << r << "/odometry.csv\n"
      << "    odometry_type: ticks\n"
      << "    wheel_radius: " << FormatDouble(o.wheel_radius) << "   # m, as configured (the true radii differ)\n"
      << "    track_width: " << FormatDouble(o.track_width) << "\n"
      << "    ticks_per_rev: " << FormatDouble(o.ticks_per_rev) << "\n"
      << "    k_wheel: " << FormatDouble(std::max(1e-8, o.slip_k)) << "   # m²/m slip variance\n";
  return y.str();
}

}  // namespace

void RecordedRunOptions::Validate() const {
  auto fail = [](const std::string& w) { throw UsageError("recorded_run: " + w); };
  if (robots < 2) fail("robots must be >= 2");
  if (!(detect_decimate >= 1)) fail("detect_decimate must be >= 1");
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
  Draws d(seed);
  const int R = o.robots;
  const int steps = static_cast<int>(std::floor(o.duration / o.dt + 1e-9)) + 1;
  const double t_end = (steps - 1) * o.dt;

  const TargetMap map = RigOf(o);
  const PinholeCamera cam = CentredCamera("onboard", o.camera_width, o.camera_height, o.camera_f);
  const PinholeCamera ocam = CentredCamera("overhead", o.overhead_width, o.overhead_height, o.overhead_f);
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

  const TrueMotion motion(o, t_end, d);
  {
    std::string csv = "k,robot,x,y,z,qw,qx,qy,qz\n";  // exact truth at the steps
    for (int k = 0; k < steps; ++k)
      for (int r = 1; r <= R; ++r)
        csv += std::to_string(k) + "," + std::to_string(r) + "," + FormatPoseCells(motion.Body(r, k * o.dt)) + "\n";
    WriteFileAtomic(dir / "sim" / "truth.csv", csv);
  }
  RecordedRunReport rep;
  rep.steps = steps;
  ImageWriter onboard(o, cam, t_end), overhead(o, ocam, t_end);
  for (int r = 1; r <= R; ++r) {
    const fs::path rdir = dir / "robots" / std::to_string(r);
    fs::create_directories(rdir / "images");
    WriteFileAtomic(rdir / "odometry.csv", EncoderTicks(o, motion, r, t_end, d));
    // Onboard images at the polling instants (±5 ms), some dropped.
    std::string list = "t,file\n";
    for (int k = 0; k < steps; ++k) {
      if (d.U() < o.drop_fraction) continue;
      const double tk = k * o.dt + 0.005 * (2 * d.U() - 1);
      onboard.Write(rdir, k, tk, motion.Body(r, tk) * map.robots.at(r).T_body_cam, map, motion, r, 200,
                    seed ^ (static_cast<uint64_t>(r) << 40) ^ static_cast<uint64_t>(k), &list);
      ++rep.onboard_images;
    }
    WriteFileAtomic(rdir / "images.csv", list);
  }
  std::string list = "t,file\n";
  for (int k = 0; k < steps; k += o.overhead_every) {
    overhead.Write(dir / "overhead", k, k * o.dt, T_world_ocam, map, motion, 0, 60, seed ^ 0xABCDEFull ^ static_cast<uint64_t>(k),
                   &list);
    ++rep.overhead_images;
  }
  WriteFileAtomic(dir / "overhead" / "images.csv", list);
  WriteFileAtomic(dir / "run.yaml", RunYaml(o, steps));
  return rep;
}

}  // namespace mrloc
