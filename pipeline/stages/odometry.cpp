// Stage 1: odometry fusion (datasets/odometry/fusion.h) → stages/odometry/inter_time.csv, the
// inter-time rows with the 21 upper-triangle covariance cells of ξ = [ρ; φ], and steps.txt.
#include <fstream>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/odometry/fusion.h"
#include "pipeline/stages/stages.h"

namespace mrloc {
namespace {

std::string CovarianceHeader() {
  std::string s;
  const char* ax[6] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) s += std::string(",cov_") + ax[r] + "_" + ax[c];
  return s;
}

}  // namespace

int OdometryStage(ProcessContext& c) {
  const RunConfig& run = c.run;
  const std::filesystem::path dir = c.stages / "odometry";
  std::vector<OdometryStreams> streams;
  for (const auto& r : run.robots) {
    OdometryStreams s;
    s.robot = r.id;
    s.odometry = run.Path(r.odometry);
    s.kind = r.odometry_type;
    s.wheel = r.wheel;
    s.gyro = run.Path(r.gyro);
    s.gyro_sigma = r.gyro_sigma;
    s.visual_odometry = run.Path(r.visual_odometry);
    streams.push_back(s);
  }
  Fingerprint fp;
  fp.Add("odometry v1").Add(c.options);
  for (const auto& s : streams) {
    fp.File(s.odometry);
    if (!s.gyro.empty()) fp.File(s.gyro);
    if (!s.visual_odometry.empty()) fp.File(s.visual_odometry);
  }
  c.runner.Cached("odometry", dir, fp.Hex(), [&](std::vector<std::string>& warnings) {
    FusedOdometry fused = FuseOdometry(streams, c.clock, run.steps);
    std::string csv = "k,robot,x,y,z,qw,qx,qy,qz" + CovarianceHeader() + "\n";
    for (const FusedIncrement& f : fused.rows) {
      csv += std::to_string(f.k) + "," + std::to_string(f.robot) + "," + FormatPoseCells(f.T_prev_cur);
      for (int a = 0; a < 6; ++a)
        for (int b = a; b < 6; ++b) {
          csv += ",";
          csv += FormatDouble(f.cov(a, b));
        }
      csv += "\n";
    }
    WriteFileAtomic(dir / "inter_time.csv", csv);
    WriteFileAtomic(dir / "steps.txt", std::to_string(fused.steps) + "\n");
    warnings = std::move(fused.warnings);
  });
  c.upstream.Add(fp.Hex());
  int steps = 0;
  std::ifstream(dir / "steps.txt") >> steps;
  return steps;
}

}  // namespace mrloc
