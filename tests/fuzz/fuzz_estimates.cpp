// ReadPoseTable on an estimates file or truth.csv (docs/formats.md §3), with its covariance
// columns: a result is finite, and each covariance is symmetric positive definite.
#include "datasets/io/measurement_io.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  CovarianceTable cov;
  const PoseTable poses = ReadPoseTable(fuzz::WriteOne(data, size, "estimates.csv"), &cov);
  fuzz::RequireFinite(FormatPoseTable(poses, cov), "estimates");
  for (const auto& [id, P] : cov) {
    fuzz::Require(poses.count(id) == 1, "a covariance without its pose");
    fuzz::Require(CovarianceProblem(P, 6).empty(), "estimate covariance let through");
  }
}
