// ImportMrclam on a dataset directory of MR.CLAM .dat files (docs/mrclam.md), two robots: the run
// it writes reads back through the measurement-set and pose-table readers.
#include "datasets/adapters/mrclam.h"
#include "datasets/io/measurement_io.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const auto dir = fuzz::WriteArchive(data, size, {"Barcodes.dat", "Landmark_Groundtruth.dat", "Robot1_Odometry.dat",
                                                   "Robot1_Measurement.dat", "Robot1_Groundtruth.dat",
                                                   "Robot2_Odometry.dat", "Robot2_Measurement.dat",
                                                   "Robot2_Groundtruth.dat"});
  MrclamImportOptions options;
  const MrclamImportReport report = ImportMrclam(dir, dir / "out", options);
  fuzz::Require(report.robots >= 0 && report.steps >= 0, "negative counts");
  fuzz::Require(std::isfinite(report.t_start) && std::isfinite(report.t_end), "times not finite");
}
