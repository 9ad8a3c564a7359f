// mrloc calibrate noise (pipeline/noise_command.h): on a run whose streams carry noise of known
// size, the robust estimates recover it; and import mrclam --noise carries it into covariances.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "pipeline/noise_command.h"
#include "pipeline/run.h"

namespace mrloc {
namespace {

using test::TempDir;
using test::WriteText;

// Two robots on arcs (turn rate switching between 0.1 and 0.3 rad/s every 10 s), truth at 50 Hz,
// odometry t,v,omega at 20 Hz with white noise σ_v, σ_w per sample, and robot 1's range and
// bearing to robot 2 at 5 Hz with noise σ_r, σ_b. The odometry's speed is `scale` times the true
// one (a wheel-radius bias).
void MakeRun(const std::filesystem::path& dir, double sv, double sw, double sr, double sb, double scale = 1) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  const double v = 0.5, T = 200;
  auto w_at = [](double t) { return std::fmod(t, 20.0) < 10 ? 0.1 : 0.3; };
  // Exact unicycle poses on a fine grid (1 ms), for truth and for the sightings.
  std::vector<std::array<double, 3>> pose[3];
  for (int r = 1; r <= 2; ++r) {
    double x = 0, y = 3.0 * (r - 1), th = 0;
    for (int i = 0; i <= static_cast<int>(T * 1000); ++i) {
      pose[r].push_back({x, y, th});
      const double w = w_at(i * 1e-3);
      x += v * std::cos(th + 0.5 * w * 1e-3) * 1e-3;
      y += v * std::sin(th + 0.5 * w * 1e-3) * 1e-3;
      th += w * 1e-3;
    }
  }
  auto at = [&](int r, double t) { return pose[r][static_cast<std::size_t>(std::lround(t * 1000))]; };
  std::string truth = "t,robot,x,y,heading\n";
  for (int i = 0; i * 0.02 <= T; ++i)
    for (int r = 1; r <= 2; ++r) {
      const auto p = at(r, i * 0.02);
      truth += FormatDouble(i * 0.02) + "," + std::to_string(r) + "," + FormatDouble(p[0]) + "," + FormatDouble(p[1]) +
               "," + FormatDouble(p[2]) + "\n";
    }
  WriteText(dir / "truth.csv", truth);
  for (int r = 1; r <= 2; ++r) {
    std::string odo = "t,v,omega\n";
    for (int i = 0; i * 0.05 <= T; ++i)
      odo += FormatDouble(i * 0.05) + "," + FormatDouble(scale * v + sv * n(rng)) + "," + FormatDouble(w_at(i * 0.05) + sw * n(rng)) + "\n";
    WriteText(dir / ("odo" + std::to_string(r) + ".csv"), odo);
  }
  std::string rel = "t,observer,target,type,x,y,z,qw,qx,qy,qz,d\n";
  for (int i = 0; i * 0.2 <= T; ++i) {
    const double t = i * 0.2;
    const auto a = at(1, t), b = at(2, t);
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double c = std::cos(a[2]), s = std::sin(a[2]);
    const double bx = c * dx + s * dy, by = -s * dx + c * dy;
    const double d = std::hypot(dx, dy) + sr * n(rng), bearing = std::atan2(by, bx) + sb * n(rng);
    rel += FormatDouble(t) + ",1,2,distance,,,,,,,," + FormatDouble(d) + "\n";
    rel += FormatDouble(t) + ",1,2,bearing," + FormatDouble(std::cos(bearing)) + "," + FormatDouble(std::sin(bearing)) + ",0,,,,,\n";
  }
  WriteText(dir / "relative.csv", rel);
  WriteText(dir / "run.yaml",
            "run:\n  dt: 0.2\n  t0: 0\n  relative: relative.csv\nground_truth:\n  source: file\n  file: truth.csv\n"
            "robots:\n  - id: 1\n    odometry: odo1.csv\n    odometry_type: velocity\n"
            "  - id: 2\n    odometry: odo2.csv\n    odometry_type: velocity\n");
}

TEST(CalibrateNoise, RecoversTheNoiseOfEveryStream) {
  TempDir tmp;
  const double sv = 0.1, sw = 0.05, sr = 0.1, sb = 0.01;
  MakeRun(tmp.path(), sv, sw, sr, sb);
  const CalibrateNoiseReport r = RunCalibrateNoise({tmp.path(), tmp / "noise.yaml"}, CommandIo{nullptr, false});
  // Per 0.2 s step (4 held samples of 0.05 s): var(e_s) = 4·(0.05 σ_v)² over ds = 0.1 m, and
  // var(e_θ) = 4·(0.05 σ_w)², all in k_yaw_per_m·ds (ds is constant, dθ is not).
  const double ds = 0.1;
  EXPECT_NEAR(r.noise.k_wheel / (4 * std::pow(0.05 * sv, 2) / ds), 1.0, 0.15);
  const double var_theta = 4 * std::pow(0.05 * sw, 2);
  EXPECT_NEAR((r.noise.k_yaw * 0.04 + r.noise.k_yaw_per_m * ds) / var_theta, 1.0, 0.2);
  EXPECT_NEAR(r.noise.robot_range_sigma / sr, 1.0, 0.1);
  EXPECT_NEAR(r.noise.robot_bearing_sigma / sb, 1.0, 0.1);
  EXPECT_EQ(r.noise.landmark_range_sigma, 0);  // no landmark stream
  EXPECT_GT(r.robot_ranges, 900);
  // The file reads back as what was estimated.
  const MrclamNoise back = LoadMrclamNoise(tmp / "noise.yaml");
  EXPECT_EQ(back.k_wheel, r.noise.k_wheel);
  EXPECT_EQ(back.robot_bearing_sigma, r.noise.robot_bearing_sigma);
}

// --horizon: with white noise the spans of 2 s give the per-step k_wheel again (the model's
// variance grows with the distance); with a 3 % speed bias, whose error grows with the distance
// squared, per-step calibration misses it and 10 s spans see it: e_s ≈ 0.03·5 m over ds = 5 m,
// e_s²/ds = 4.5e-3 m²/m on every span, read as the median of χ²₁: k_wheel ≈ 4.5e-3/0.4549.
TEST(CalibrateNoise, HorizonKeepsWhiteNoiseAndSeesABias) {
  TempDir white, biased;
  MakeRun(white.path(), 0.1, 0.05, 0.1, 0.01);
  MakeRun(biased.path(), 0.001, 0.05, 0.1, 0.01, 1.03);
  const CommandIo io{nullptr, false};
  const double k1 = RunCalibrateNoise({white.path(), white / "a.yaml"}, io).noise.k_wheel;
  const CalibrateNoiseReport r2 = RunCalibrateNoise({white.path(), white / "b.yaml", 2.0}, io);
  EXPECT_NEAR(r2.noise.k_wheel / k1, 1.0, 0.25);
  EXPECT_LT(10 * r2.odometry_steps, 11 * RunCalibrateNoise({white.path(), white / "c.yaml"}, io).odometry_steps / 10);
  const double b1 = RunCalibrateNoise({biased.path(), biased / "a.yaml"}, io).noise.k_wheel;
  const double b10 = RunCalibrateNoise({biased.path(), biased / "b.yaml", 10.0}, io).noise.k_wheel;
  EXPECT_NEAR(b10 / (4.5e-3 / 0.4549), 1.0, 0.15);
  EXPECT_GT(b10, 20 * b1);
  EXPECT_THROW(RunCalibrateNoise({white.path(), white / "d.yaml", -1.0}, io), InputError);
}

// k_turn: a robot that turns in place at 0.5 rad/s for 200 s while its tracked point wanders
// with variance 3e-4 m² per radian on each axis (truth at 50 Hz, exact odometry): the per-step
// calibration recovers it.
TEST(CalibrateNoise, RecoversTheNoiseOfTurningInPlace) {
  TempDir tmp;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1);
  const double k_turn = 3e-4, w = 0.5, T = 200;
  std::string truth = "t,robot,x,y,heading\n", odo = "t,v,omega\n";
  double x = 0, y = 0;
  const double sigma = std::sqrt(k_turn * w * 0.02);  // per 0.02 s truth sample
  for (int i = 0; i * 0.02 <= T; ++i) {
    truth += FormatDouble(i * 0.02) + ",1," + FormatDouble(x) + "," + FormatDouble(y) + "," +
             FormatDouble(std::remainder(w * i * 0.02, 2 * M_PI)) + "\n";
    x += sigma * n(rng);
    y += sigma * n(rng);
  }
  for (int i = 0; i * 0.05 <= T; ++i) odo += FormatDouble(i * 0.05) + ",0," + FormatDouble(w) + "\n";
  WriteText(tmp / "truth.csv", truth);
  WriteText(tmp / "odo1.csv", odo);
  WriteText(tmp / "run.yaml", "run:\n  dt: 0.2\n  t0: 0\nground_truth:\n  source: file\n  file: truth.csv\n"
                              "robots:\n  - id: 1\n    odometry: odo1.csv\n    odometry_type: velocity\n");
  const CalibrateNoiseReport r = RunCalibrateNoise({tmp.path(), tmp / "noise.yaml"}, CommandIo{nullptr, false});
  EXPECT_NEAR(r.noise.k_turn / k_turn, 1.0, 0.15);
  EXPECT_EQ(LoadMrclamNoise(tmp / "noise.yaml").k_turn, r.noise.k_turn);
}

}  // namespace
}  // namespace mrloc
