// Line plots for the papers' figures (Knuth & Barooah Sec. 6–7): x/y axes with ticks, axis
// labels, a title, a legend outside the axes (so it covers no data), one polyline per series,
// with an optional shaded band (a 95 % interval) and dashed reference lines (χ² bounds, the
// CRLB). Each figure is written three ways: NAME.png (OpenCV's drawing API), NAME.gp (a gnuplot
// script holding its data) and, when gnuplot is on PATH, NAME.svg and NAME.pdf from that script
// for LaTeX. gnuplot (Debian's gnuplot-nox) draws the vector figures rather than vector code of
// our own; the .gp can be edited and rerun (`gnuplot NAME.gp`) to restyle a figure for a paper.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mrloc {

enum class LineStyle { kSolid, kDashed };

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // same length; NaN y values break the line
  std::vector<double> lo = {}, hi = {};  // a band from lo to hi at each x (empty: none)
  LineStyle style = LineStyle::kSolid;
  int colour = -1;           // palette index; -1: the series' own index (a band and its bounds can share one)
};

struct PlotOptions {
  std::string title;
  std::string x_label = "step k";
  std::string y_label;
  int width = 900;   // pixels
  int height = 560;  // pixels
  bool equal_axes = false;  // one metre is as long on x as on y (paths); else y starts at 0
  double y_cap = 0;  // > 0 (not with equal_axes): the y axis ends at most here; lines above leave the plot
};

// Where the axes are drawn in the PNG, in pixels: for tests and for callers that annotate.
struct PlotArea {
  int x = 0, y = 0, width = 0, height = 0;
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;  // the data range of the axes
  // Pixels between the baselines of the legend's rows (22), fewer (at least 8, the text scaled
  // with them) when that many rows would run past the figure's bottom.
  int legend_pitch = 22;
};
PlotArea LayoutPlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

// Draws `series` into `path` (a .png name; atomically), its gnuplot script beside it (.gp), and
// the .svg and .pdf when gnuplot can be run. Returns whether the vector figures were written
// (false: gnuplot is not on PATH or failed; the .gp stays, to run by hand). Throws
// std::runtime_error if the PNG or the script cannot be written.
bool WriteLinePlot(const std::filesystem::path& path, const std::vector<PlotSeries>& series,
                   const PlotOptions& options);

// One figure for WriteLinePlots.
struct LinePlot {
  std::filesystem::path path;  // the .png
  std::vector<PlotSeries> series;
  PlotOptions options;
};

// WriteLinePlot of every figure, `jobs` at a time (0: one per core): a figure's time is mostly
// its gnuplot process, so figures drawn side by side take the time of one on each core. Returns
// how many got their vector figures. The first exception any figure threw is rethrown once all
// have finished.
int WriteLinePlots(const std::vector<LinePlot>& plots, int jobs);

// "Nice" tick values covering [lo, hi]: steps of 1, 2 or 5 × 10^n, about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

// The gnuplot script of a figure whose outputs are `svg` and `pdf` (file names only).
std::string GnuplotScript(const std::vector<PlotSeries>& series, const PlotOptions& options, const std::string& svg,
                          const std::string& pdf);

}  // namespace mrloc
