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
    double rot_rms_lo = 0, rot_rms_hi = 0;  // of point.rot_rms, radians
  };
  std::vector<Row> Rows() const;

  // The whole team at step k: RMS over every robot and trial, √(Σ‖e‖² / n), of the position and
  // of the orientation angle (Nerurkar et al. 2009, Fig. 5–6: "the RMS error in the robots'
  // position estimates"), with the intervals of the same replicates (a trial's weight applies to
  // all its robots).
  struct TeamRow {
    int k = 0;
    long n = 0;  // errors at k: robots × trials
    double rms = 0, rms_lo = 0, rms_hi = 0;
    double rot_rms = 0, rot_rms_lo = 0, rot_rms_hi = 0;
  };
  std::vector<TeamRow> TeamRows() const;

  // Poisson(1) weight of trial t in replicate b.
  static int Weight(std::uint64_t seed, std::uint64_t trial, int replicate);

 private:
  struct Acc {
    std::vector<double> w, sx, sy, sz, sq, sr;  // per replicate: Σw, Σw·e, Σw·‖e‖², Σw·e_rot²
  };
  struct TeamPoint {
    long n = 0;
    double sq = 0, sr = 0;  // Σ‖e‖², Σ e_rot²
  };
  int replicates_;
  std::uint64_t seed_;
  ErrorStatistics point_;
  std::map<PoseId, Acc> acc_;
  std::map<int, TeamPoint> team_point_;  // k → unweighted sums over robots and trials
  std::map<int, Acc> team_;              // k → weighted sums (w: Σ weights of the errors)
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
