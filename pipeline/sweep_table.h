// The final-step view of a study with a sweep (reproduce; docs/formats.md §7): per variant and
// estimator, the final error at each sweep value with its 95 % interval, the outlier-rejection
// totals where the batch wrote rejection.csv, and each method's breakdown value: the first sweep
// value at which its final error exceeds twice its error at the first value (the outlier study's
// breakdown rate, when the sweep is outlier_fraction and the first value is 0).
#pragma once

#include <string>
#include <vector>

#include "evaluate/plot.h"

namespace mrloc {

struct FinalPoint {
  std::string value, variant, estimator;
  double rms = 0, rms_lo = 0, rms_hi = 0;  // final-step position RMS and its interval
  // From rejection.csv (rejection.h), empty where none: totals and ratios as written there.
  std::string rejected, outliers, precision, recall;
};

// final.csv: SWEEP,variant,estimator,rms,rms_lo,rms_hi,rejected,outliers,precision,recall.
std::string FinalCsv(const std::vector<FinalPoint>& points, const std::string& sweep);
// A Markdown table, one row per (variant, estimator) and sweep value, then the breakdown values.
std::string FinalMarkdown(const std::vector<FinalPoint>& points, const std::string& sweep);
// The first value of `points` of one (variant, estimator), in sweep order, whose rms exceeds twice
// the first one's; "" if none does.
std::string BreakdownValue(const std::vector<FinalPoint>& curve);
// Per sweep value and variant, each estimator's share of the gap it closes between `from` and the
// best (lowest final RMS) of `to`: (rms_from − rms_X)/(rms_from − rms_best), as a percentage;
// "–" where that gap is not positive. A Markdown table, one row per (variant, estimator) other
// than `from` and `to`, one column per sweep value; then the gap itself, rms_from − rms_best.
std::string GapMarkdown(const std::vector<FinalPoint>& points, const std::string& sweep, const std::string& from,
                        const std::vector<std::string>& to);
// One series per (variant, estimator) against the numeric sweep value, with its 95 % interval as
// the series' band when `with_intervals`; values that are not numbers are skipped.
std::vector<PlotSeries> FinalSeries(const std::vector<FinalPoint>& points, bool with_intervals);

// A study's figures per base estimator (the name before '@': rpgo with rpgo@gate, rpgo@gnc, ...),
// so that each figure holds a handful of curves: `rms`, each curve's final RMS with its 95 % band
// and `reference` (dead reckoning) dashed in every group; `rejection`, each curve's rejection
// precision (solid) and recall (dashed, the curve's colour) against the sweep, of the curves
// that reject a row at some value (a precision), so empty when none does. A curve has the same colour in both. `y_cap` is twice the reference's
// largest final RMS (a curve above it is worse than dead reckoning by 2×: broken down), 0 without
// a reference. The reference gets no group of its own.
struct FinalFigure {
  std::string base;
  std::vector<PlotSeries> rms, rejection;
  double y_cap = 0;
};
std::vector<FinalFigure> FinalFigures(const std::vector<FinalPoint>& points, const std::string& reference);

}  // namespace mrloc
