// Per-step statistics across trials with 95% confidence intervals, by a streaming Poisson
// bootstrap (Hanley & MacGibbon 2006; Oza 2005): trial t enters bootstrap replicate b with
// weight w_tb ~ Poisson(1), drawn from a hash of (seed, t, b). So the intervals do not depend
// on the order in which trials arrive, any trial can be added at any time, and memory holds
// replicates × (k, robot) accumulators however many trials there are.
//
// Within a replicate, with frequency weights: mean = Σw e / W, bias = ‖mean‖,
// std = √((Σw‖e‖² − W‖mean‖²)/(W − 1)), RMS = √(Σw‖e‖²/W). The interval of each statistic is
// the 2.5–97.5 percentile range of its replicates.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "evaluate/errors.h"

namespace mrloc {

class BootstrapStatistics {
 public:
  // replicates >= 0; with 0, no intervals are computed (the bounds are NaN).
  BootstrapStatistics(int replicates, std::uint64_t seed);

  // The errors of one trial; `trial` identifies it (its index in the study).
  void AddTrial(std::uint64_t trial, const std::vector<PoseError>& errors);

  struct Row {
    ErrorStatistics::Row point;  // the plain (unweighted) statistics
    double bias_lo = 0, bias_hi = 0;
    double std_lo = 0, std_hi = 0;
    double rms_lo = 0, rms_hi = 0;
  };
  std::vector<Row> Rows() const;

  // Poisson(1) weight of trial t in replicate b.
  static int Weight(std::uint64_t seed, std::uint64_t trial, int replicate);

 private:
  struct Acc {
    std::vector<double> w, sx, sy, sz, sq;  // per replicate: Σw, Σw·e, Σw·‖e‖²
  };
  int replicates_;
  std::uint64_t seed_;
  ErrorStatistics point_;
  std::map<PoseId, Acc> acc_;
};

// Percentile p in [0, 1] of v (sorted in place), interpolated linearly between order
// statistics; NaN for an empty v.
double Percentile(std::vector<double>& v, double p);

// The mean of each column over its samples, with a 95 % percentile-bootstrap interval:
// `replicates` resamples of the sample indices with replacement (std::mt19937_64(seed)), the
// same resamples for every column. columns[c][i] is sample i of column c; all columns have the
// same length. With replicates = 0 or one sample, the interval is the mean itself.
struct MeanInterval {
  double mean = 0, lo = 0, hi = 0;
};
std::vector<MeanInterval> BootstrapMeans(const std::vector<std::vector<double>>& columns, int replicates,
                                         std::uint64_t seed);

}  // namespace mrloc
