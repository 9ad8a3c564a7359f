// What `mrloc batch` draws beside its tables (docs/formats.md §6): the filtering CRLB of the
// table robot and the bias and std plots, from the batch's request and its group statistics.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "evaluate/tables.h"
#include "pipeline/batch.h"

namespace mrloc {

// The filtering CRLB of robot `table_robot` per step (evaluate/crlb.h), as the RMS of the bounds of
// the first 5 trials whose sets carry truth and covariances on every row; empty when none does.
// The bound depends on each trial's paths and measurements, hence the mean.
std::map<int, double> BatchCrlb(const BatchRequest& request, const std::string& variant);

// bias.png and std.png, Fig. 14 style: the table robot's bias and std of position error against
// bias.png, std.png and rms.png (with .gp, .svg, .pdf; evaluate/plot.h) of the table robot against
// k, one line per group with its 95 % bootstrap interval shaded (when bootstrapped), std with
// `crlb` dashed where given. An estimator that ignores inter-robot rows
// (dr) gives the same curve on every variant: it is drawn once, under its name (with landmarks it
// is another estimate, drawn per variant).
void WriteBiasStdPlots(const BatchRequest& request, const std::vector<GroupStatistics>& groups,
                       const std::map<int, double>& crlb);

}  // namespace mrloc
