// Line plots as PNG with OpenCV's drawing API: x/y axes with ticks, axis labels, a title and a
// legend, one polyline per series. Enough for the bias/std-against-time figures of Knuth &
// Barooah Sec. 6–7; not a general plotting library.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mrloc {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // same length; NaN y values break the line
};

struct PlotOptions {
  std::string title;
  std::string x_label = "step k";
  std::string y_label;
  int width = 900;   // pixels
  int height = 560;  // pixels
};

// Draws `series` and writes a PNG to `path` (atomically). Throws std::runtime_error if the
// image cannot be written.
void WriteLinePlot(const std::filesystem::path& path, const std::vector<PlotSeries>& series,
                   const PlotOptions& options);

// "Nice" tick values covering [lo, hi]: steps of 1, 2 or 5 × 10^n, about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

}  // namespace mrloc
