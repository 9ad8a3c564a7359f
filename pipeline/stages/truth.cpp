// Stage 3: ground truth at the steps → stages/truth/truth.csv, from the overhead camera
// (`mrloc detect --overhead`) or from a file of timed poses resampled at the steps
// (datasets/io/truth.h).
#include <map>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "datasets/io/truth.h"
#include "pipeline/detect_command.h"
#include "pipeline/stages/stages.h"

namespace mrloc {

namespace {

// The file's samples at steps 0..steps−1, interpolated between samples at most dt + 2·tolerance
// apart.
void ResampleTruthFile(const ProcessContext& c, int steps, const std::filesystem::path& out,
                       std::vector<std::string>& warnings) {
  long duplicates = 0;
  const TruthSamples samples = ReadTruthSamples(c.run.Path(c.run.truth_file), &duplicates);
  if (duplicates) warnings.push_back("ground truth: " + std::to_string(duplicates) + " duplicate time(s) ignored");
  const double max_span = c.clock.dt + 2 * c.clock.tolerance;
  std::map<std::pair<int, int>, std::string> rows;  // (k, robot) → cells, in k order
  for (const auto& rc : c.run.robots) {
    const auto it = samples.find(rc.id);
    long missing = 0;
    for (int k = 0; k < steps; ++k) {
      const double t = c.clock.t0 + k * c.clock.dt;
      const auto T = it == samples.end() ? std::nullopt : TruthAt(it->second, t, max_span);
      if (!T) {
        ++missing;
        continue;
      }
      rows[{k, rc.id}] = std::to_string(k) + "," + std::to_string(rc.id) + "," + FormatPoseCells(*T) + "\n";
    }
    if (missing)
      warnings.push_back("ground truth: robot " + std::to_string(rc.id) + " has no truth at " +
                         std::to_string(missing) + " of " + std::to_string(steps) + " steps (gaps)");
  }
  std::string csv = "k,robot,x,y,z,qw,qx,qy,qz\n";
  for (const auto& [key, row] : rows) csv += row;
  WriteFileAtomic(out / "truth.csv", csv);
}

}  // namespace

void TruthStage(ProcessContext& c, int steps) {
  const RunConfig& run = c.run;
  const std::filesystem::path dir = c.stages / "truth";
  const bool overhead = run.truth_source == TruthSource::kOverhead;
  Fingerprint fp;
  fp.Add("truth v1").Add(c.options).Add(std::to_string(steps));
  if (overhead) {
    fp.File(run.Path(run.truth_camera)).File(run.Path(run.truth_pose)).File(run.Path(run.targets));
    fp.ImageList(run.Path(run.truth_images));
  } else {
    fp.File(run.Path(run.truth_file));
  }
  c.runner.Cached("ground truth (" + std::string(NameOf(run.truth_source)) + ")", dir, fp.Hex(),
                  [&](std::vector<std::string>& warnings) {
                    if (!overhead) return ResampleTruthFile(c, steps, dir, warnings);
                    DetectRequest d = RunDetectRequest(c, run.truth_images, run.truth_camera, dir);
                    d.overhead = run.Path(run.truth_pose);
                    d.overhead_options.body_z = run.body_z;
                    for (const auto& x : RunDetect(d, c.io).warnings) warnings.push_back("overhead camera: " + x);
                  });
  c.upstream.Add(fp.Hex());
}

}  // namespace mrloc
