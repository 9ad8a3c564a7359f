// ReadMeasurementSet on a measurement-set directory (docs/formats.md §2), with and without the
// covariance columns: every pose, measurement and covariance of a result is finite, quaternions
// are unit, and covariances are symmetric positive definite.
#include "datasets/io/measurement_io.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const auto dir = fuzz::WriteArchive(data, size, {"initial.csv", "inter_time.csv", "inter_robot.csv", "landmarks.csv",
                                                   "inter_landmark.csv", "truth.csv", "meta.yaml", "outliers.csv"});
  const MeasurementSet set = ReadMeasurementSet(dir);
  fuzz::RequireFinite(FormatInterRobot(set.inter_robot), "inter_robot");
  fuzz::RequireFinite(FormatInterLandmark(set.landmark_rows), "inter_landmark");
  fuzz::RequireFinite(FormatLandmarks(set.landmarks), "landmarks");
  for (const auto& [robot, T] : set.initial) fuzz::RequirePose(T, "initial");
  for (const auto& row : set.inter_time) {
    fuzz::RequireFinite(FormatPoseCells(row.T_prev_curr), "inter_time");
    fuzz::RequirePose(row.T_prev_curr, "inter_time");
    if (row.cov.size()) fuzz::Require(CovarianceProblem(row.cov, 6).empty(), "inter_time covariance let through");
  }
  for (const auto& row : set.inter_robot)
    if (row.cov.size())
      fuzz::Require(CovarianceProblem(row.cov, TangentDim(TypeOf(row.z))).empty(), "inter_robot covariance let through");
  for (const auto& row : set.landmark_rows)
    if (row.cov.size())
      fuzz::Require(CovarianceProblem(row.cov, TangentDim(TypeOf(row.z))).empty(), "landmark covariance let through");
  for (const auto& [robot, P] : set.initial_cov) fuzz::Require(CovarianceProblem(P, 6).empty(), "initial covariance let through");
  if (set.truth) fuzz::RequireFinite(FormatPoseTable(*set.truth), "truth");
}
