// Stages 4 and 5: the measurement set (docs/formats.md §2) from the stages before it and the
// run's precomputed files, and its projections to each variant. Cached as one unit: it reruns
// when any stage before it or any of those files changed.
#include <algorithm>
#include <iostream>
#include <set>
#include <sstream>

#include "datasets/io/covariance_io.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"
#include "estimate/graph/variant.h"
#include "pipeline/stages/stages.h"

namespace mrloc {
namespace fs = std::filesystem;
namespace {

// The rows of stages/odometry and stages/detect_I, up to step K, with their covariances.
void ReadStageRows(const ProcessContext& c, int K, MeasurementSet* set) {
  CsvReader r(c.stages / "odometry" / "inter_time.csv", {"k", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"});
  const bool odo_cov = HasCovarianceColumns(r, 9);
  while (r.Next())
    set->inter_time.push_back(
        {r.Int(0), r.Int(1), ReadPoseCells(r, 2), r.line(), odo_cov ? ReadCovarianceCells(r, 9, 6) : Covariance()});
  for (const auto& rc : c.run.robots) {
    if (rc.images.empty()) continue;
    CsvReader d(c.stages / ("detect_" + std::to_string(rc.id)) / "inter_robot.csv",
                {"k", "observer", "target", "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
    const bool det_cov = HasCovarianceColumns(d, 12);
    while (d.Next()) {
      const int k = d.Int(0);
      if (k > K) continue;
      set->inter_robot.push_back({k, d.Int(1), d.Int(2), PoseMeasurement{ReadPoseCells(d, 4)}, d.line(),
                                  det_cov ? ReadCovarianceCells(d, 12, 6) : Covariance()});
    }
  }
}

// relative.csv or landmark_relative.csv: rows at times, associated with steps 0..K
// (datasets/io/steps.h), with their covariance columns if the file has them. `each(row, k,
// observer, other, z, cov)` takes a row of a robot of the run and
// returns false when `other` is not in the run. Rows of another time span are only counted.
template <class Each>
void ReadTimedRows(const ProcessContext& c, const std::set<int>& ids, const std::string& rel, const char* other_column,
                   int K, std::vector<std::string>& warnings, const Each& each) {
  const fs::path file = c.run.Path(rel);
  CsvReader r(file, {"t", "observer", other_column, "type", "x", "y", "z", "qw", "qx", "qy", "qz", "d"});
  const bool with_cov = HasCovarianceColumns(r, 12);
  long unassociated = 0, unknown_robot = 0, outside = 0;
  while (r.Next()) {
    const double t = r.Double(0);
    if (!c.clock.InSpan(t, K)) {
      ++outside;
      continue;
    }
    const auto k = c.clock.StepOf(t);
    if (!k || *k > K) {
      ++unassociated;
      continue;
    }
    const Measurement z = ReadMeasurementCells(r);
    const Covariance cov = with_cov ? ReadCovarianceCells(r, 12, TangentDim(TypeOf(z))) : Covariance();
    if (!ids.count(r.Int(1)) || !each(r, static_cast<int>(*k), r.Int(1), r.Int(2), z, cov)) ++unknown_robot;
  }
  if (unassociated)
    warnings.push_back(rel + ": " + std::to_string(unassociated) + " measurement(s) more than " +
                       FormatDouble(c.clock.tolerance) + " s from a step (dropped, counted)");
  if (c.io.log && outside)
    *c.io.log << "mrloc process: " << outside << " measurement(s) of " << rel << " outside this run's time span\n";
  if (unknown_robot)
    warnings.push_back(rel + ": " + std::to_string(unknown_robot) + " measurement(s) of robots or landmarks not in the run");
}

void ReadPrecomputed(const ProcessContext& c, int K, MeasurementSet* set, std::vector<std::string>& warnings) {
  const RunConfig& run = c.run;
  std::set<int> ids;
  for (const auto& rc : run.robots) ids.insert(rc.id);
  if (!run.relative.empty()) {
    ReadTimedRows(c, ids, run.relative, "target", K, warnings,
                  [&](const CsvReader& r, int k, int i, int j, const Measurement& z, const Covariance& cov) {
                    if (!ids.count(j)) return false;
                    if (i == j) throw InputError(r.path(), r.line(), "observer and target are the same robot");
                    set->inter_robot.push_back({k, i, j, z, r.line(), cov});
                    return true;
                  });
  }
  if (!run.landmarks.empty()) set->landmarks = ReadLandmarkMap(run.Path(run.landmarks));
  if (!run.landmark_relative.empty()) {
    ReadTimedRows(c, ids, run.landmark_relative, "landmark", K, warnings,
                  [&](const CsvReader& r, int k, int i, int l, const Measurement& z, const Covariance& cov) {
                    const auto it = set->landmarks.find(l);
                    if (it == set->landmarks.end()) return false;
                    if (!IsPointType(TypeOf(z)))
                      throw InputError(r.path(), r.line(), "a landmark is a point: position, bearing or distance only");
                    set->landmark_rows.push_back({k, i, l, it->second, z, r.line(), cov});
                    return true;
                  });
    std::stable_sort(set->landmark_rows.begin(), set->landmark_rows.end(),
                     [](const LandmarkRow& a, const LandmarkRow& b) { return a.k < b.k; });
  }
  std::stable_sort(set->inter_robot.begin(), set->inter_robot.end(),
                   [](const InterRobotRow& a, const InterRobotRow& b) { return a.k < b.k; });
}

// Truth, and the initial poses from it (Assumption 1: known at k = 0).
void ReadTruth(const ProcessContext& c, MeasurementSet* set) {
  const fs::path file = c.stages / "truth" / "truth.csv";
  PoseTable truth = ReadPoseTable(file);
  for (const auto& rc : c.run.robots) {
    const auto it = truth.find(PoseId{rc.id, 0});
    if (it == truth.end())
      throw InputError(file, 0, "robot " + std::to_string(rc.id) + " has no ground truth at step 0, so its initial "
                                "pose (Assumption 1) is unknown");
    set->initial[rc.id] = it->second;
  }
  set->truth = std::move(truth);
}

// Rows of which only some carry a covariance (the cameras' poses and a relative.csv without the
// columns) are written without any: a file has the columns on every row or on none.
template <class Rows>
void WarnPartialCovariance(const char* what, const Rows& rows, std::vector<std::string>& warnings) {
  long with = 0;
  for (const auto& r : rows) with += r.cov.size() > 0;
  if (with > 0 && with < static_cast<long>(rows.size()))
    warnings.push_back(std::to_string(rows.size() - with) + " of " + std::to_string(rows.size()) + " " + what +
                       " measurements have no covariance: the set is written without covariances for them all");
}

MeasurementSet BuildSet(const ProcessContext& c, int steps, std::vector<std::string>& warnings) {
  const RunConfig& run = c.run;
  MeasurementSet set;
  ReadStageRows(c, steps - 1, &set);
  ReadPrecomputed(c, steps - 1, &set, warnings);
  ReadTruth(c, &set);
  WarnPartialCovariance("inter-robot", set.inter_robot, warnings);
  WarnPartialCovariance("landmark", set.landmark_rows, warnings);
  for (const auto& rc : run.robots) {
    bool seen = false;
    for (const auto& row : set.inter_robot) seen |= row.observer == rc.id || row.target == rc.id;
    if (!seen) warnings.push_back("robot " + std::to_string(rc.id) + " is never seen and sees no one: no inter-robot measurements");
  }
  std::ostringstream meta;
  meta << "# mrloc process: measurement set of recorded run " << run.name << "\nrobots: " << run.robots.size()
       << "\nsteps: " << steps << "\ndt: " << FormatDouble(run.dt) << "\nt0: " << FormatDouble(run.t0)
       << "\nsource: " << run.dir.string() << "\n";
  set.meta_yaml = meta.str();
  return set;
}

}  // namespace

MeasurementSet MeasurementStage(ProcessContext& c, int steps, ProcessReport* rep) {
  const RunConfig& run = c.run;
  for (const std::string* f : {&run.relative, &run.landmarks, &run.landmark_relative})
    if (!f->empty()) c.upstream.File(run.Path(*f));
  const fs::path mdir = c.req.out / "measurements";
  rep->measurements = mdir / "pose";
  c.runner.Cached(
      "measurement set and projections", mdir, c.upstream.Hex(),
      [&](std::vector<std::string>& warnings) {
        const MeasurementSet built = BuildSet(c, steps, warnings);
        WriteMeasurementSetAtomic(rep->measurements, built);
        for (const auto& v : c.req.variants)
          if (v != "pose") WriteMeasurementSetAtomic(mdir / v, ApplyVariant(built, v));
      },
      [&] { return fs::exists(rep->measurements / "truth.csv"); });
  // The set as written, whether just built or cached: the estimators then see the same bytes on
  // a fresh run and a resumed one (the reader normalises quaternions; memory does not).
  MeasurementSet set = ReadMeasurementSet(rep->measurements);
  rep->inter_robot_rows = static_cast<long>(set.inter_robot.size());
  rep->landmark_rows = static_cast<long>(set.landmark_rows.size());
  rep->truth_rows = set.truth ? static_cast<long>(set.truth->size()) : 0;
  return set;
}

}  // namespace mrloc
