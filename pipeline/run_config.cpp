// run.yaml (docs/run-format.md): its schema is the fields of RunConfig and RunRobotConfig
// (run.h); this file reads and checks it, and writes the values in effect.
#include <cmath>
#include <sstream>

#include "estimate/common/error.h"
#include "pipeline/run.h"
#include "pipeline/yaml_fields.h"

namespace mrloc {

namespace fs = std::filesystem;

RunConfig LoadRunConfig(const fs::path& run_dir) {
  const fs::path file = run_dir / "run.yaml";
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) throw InputError(run_dir, 0, "not a run directory");
  if (!fs::exists(file, ec)) throw InputError(file, 0, "missing: a run directory holds run.yaml (docs/run-format.md)");
  const YAML::Node root = LoadYamlFile(file, {"run", "ground_truth", "robots"});
  RunConfig run;
  run.dir = run_dir;
  run.name = run_dir.filename().string();
  {
    FieldReader r(root["run"], file, "run");
    run.VisitRunFields(r);
    r.Finish();
  }
  {
    FieldReader r(root["ground_truth"], file, "ground_truth");
    run.VisitTruthFields(r);
    r.Finish();
  }
  const YAML::Node robots = root["robots"];
  if (!robots || !robots.IsSequence() || robots.size() == 0)
    throw InputError(file, robots ? LineOf(robots) : 0, "robots: expected a list of robots (id, odometry, ...)");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    RunRobotConfig rc;
    FieldReader r(robots[i], file, "robots[" + std::to_string(i) + "]");
    rc.VisitFields(r);
    r.Finish();
    const long line = LineOf(robots[i]);
    if (rc.id < 1) throw InputError(file, line, "robots[" + std::to_string(i) + "].id must be >= 1");
    for (const auto& other : run.robots)
      if (other.id == rc.id) throw InputError(file, line, "robot " + std::to_string(rc.id) + " is listed twice");
    if (rc.odometry.empty()) throw InputError(file, line, "robot " + std::to_string(rc.id) + ": odometry is required");
    if (rc.images.empty() != rc.camera.empty())
      throw InputError(file, line, "robot " + std::to_string(rc.id) + ": images and camera go together");
    try {
      rc.wheel.Validate();
    } catch (const UsageError& e) {
      throw InputError(file, line, "robot " + std::to_string(rc.id) + ": " + e.what());
    }
    if (!(rc.gyro_sigma > 0)) throw InputError(file, line, "robot " + std::to_string(rc.id) + ": gyro_sigma must be > 0");
    run.robots.push_back(rc);
  }
  if (!(run.dt > 0)) throw InputError(file, 0, "run.dt must be > 0");
  if (!(run.detect_decimate >= 1) || !std::isfinite(run.detect_decimate))
    throw InputError(file, 0, "run.detect_decimate must be >= 1");
  if (run.steps < 0) throw InputError(file, 0, "run.steps must be >= 0");
  // Every referenced file must exist: a missing stream is a clear error, never a silent drop.
  auto need = [&](const std::string& key, const std::string& rel) {
    if (rel.empty()) return;
    if (!fs::exists(run.Path(rel), ec)) throw InputError(file, 0, key + ": " + run.Path(rel).string() + " not found");
  };
  bool any_images = false;
  for (const auto& rc : run.robots) {
    const std::string who = "robot " + std::to_string(rc.id);
    need(who + " odometry", rc.odometry);
    need(who + " camera", rc.camera);
    need(who + " images", rc.images);
    need(who + " gyro", rc.gyro);
    need(who + " visual_odometry", rc.visual_odometry);
    any_images |= !rc.images.empty();
  }
  if (run.truth_source == TruthSource::kOverhead) {
    if (run.truth_camera.empty() || run.truth_pose.empty() || run.truth_images.empty())
      throw InputError(file, 0, "ground_truth: source overhead needs camera, pose and images");
    need("ground_truth.camera", run.truth_camera);
    need("ground_truth.pose", run.truth_pose);
    need("ground_truth.images", run.truth_images);
    any_images = true;
  } else {
    if (run.truth_file.empty()) throw InputError(file, 0, "ground_truth: source file needs file");
    need("ground_truth.file", run.truth_file);
  }
  if (any_images && run.targets.empty()) throw InputError(file, 0, "run.targets (the target map) is needed with images");
  need("run.targets", run.targets);
  need("run.relative", run.relative);
  need("run.landmarks", run.landmarks);
  need("run.landmark_relative", run.landmark_relative);
  if (!run.landmark_relative.empty() && run.landmarks.empty())
    throw InputError(file, 0, "run.landmark_relative needs run.landmarks (the landmark map)");
  return run;
}

std::string RunConfigYaml(const RunConfig& run) {
  RunConfig copy = run;
  std::string out;
  {
    FieldWriter w("run");
    copy.VisitRunFields(w);
    out += w.str();
  }
  {
    FieldWriter w("ground_truth");
    copy.VisitTruthFields(w);
    out += w.str();
  }
  out += "robots:\n";
  for (RunRobotConfig rc : copy.robots) {
    FieldWriter w("x");
    rc.VisitFields(w);
    // "x:\n  id: 1\n  camera: ..." → "  - id: 1\n    camera: ..."
    std::istringstream lines(w.str());
    std::string line;
    std::getline(lines, line);
    bool first = true;
    while (std::getline(lines, line)) {
      out += (first ? "  - " : "    ") + line.substr(2) + "\n";
      first = false;
    }
  }
  return out;
}

}  // namespace mrloc
