// Filter consistency: the normalized estimation error squared (NEES; Bar-Shalom, Li & Kirubarajan
// 2001, Sec. 5.4) of estimates that carry a covariance, per (k, robot) averaged over trials, with
// the two-sided 95 % χ² bounds for that many trials: a consistent estimator's average NEES over N
// trials is χ²(d·N)/N, with mean d.
//   pose      ξᵀP⁻¹ξ, ξ = Log(T̂⁻¹T) (the truth T = T̂·Exp(ξ)), d = 6
//   position  eᵀ(R̂ P_ρρ R̂ᵀ)⁻¹e, e = t̂ − t (the translation of T̂·Exp(ξ) is t̂ + R̂ρ), d = 3
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "estimate/common/chi_square.h"  // ChiSquareQuantile
#include "estimate/graph/measurement_set.h"

namespace mrloc {

struct NeesValue {
  double pose = 0;
  double position = 0;
};
// One estimate's NEES against the truth.
NeesValue Nees(const SE3& truth, const SE3& estimate, const Mat6& cov);

class NeesStatistics {
 public:
  // One trial: every (k, robot) with truth, an estimate and a covariance.
  void AddTrial(const PoseTable& truth, const PoseTable& estimates, const CovarianceTable& cov);

  struct Row {
    PoseId id;
    long n = 0;                      // trials
    double pose = 0, position = 0;   // mean NEES over the trials
    double pose_lo = 0, pose_hi = 0, position_lo = 0, position_hi = 0;  // 95 % χ² bounds
  };
  std::vector<Row> Rows() const;
  // Per robot, the mean over its steps of the per-step means, with the bounds for the fewest
  // trials of any step (not for steps × trials samples: a trial's steps are correlated).
  std::vector<Row> AverageOverSteps() const;
  // Rows() then AverageOverSteps(): the rows of nees.csv.
  std::vector<Row> AllRows() const;
  bool empty() const { return acc_.empty(); }

 private:
  struct Acc {
    long n = 0;
    double pose = 0, position = 0;
  };
  std::map<PoseId, Acc> acc_;
};

// nees.csv: [variant,estimator,]k,robot,n,nees,nees_lo,nees_hi,position_nees,position_lo,position_hi
// (`prefix` holds the leading cells with their commas, `prefix_header` their names).
std::string NeesCsv(const std::vector<NeesStatistics::Row>& rows, const std::string& prefix_header = "",
                    const std::string& prefix = "");

// nees.png: robot `robot`'s average pose NEES against k, one line per named group (its
// NeesStatistics::Rows()), with the first group's 95 % χ² band drawn as two lines. The y axis
// ends at most at kNeesPlotCap times the band's top: an overconfident group leaves the plot there
// rather than squeezing the band to the axis. Groups without rows of that robot are left out;
// nothing is written when none has any.
inline constexpr double kNeesPlotCap = 4;
void WriteNeesPlot(const std::filesystem::path& path,
                   const std::vector<std::pair<std::string, std::vector<NeesStatistics::Row>>>& groups, int robot);

}  // namespace mrloc
