#include "evaluate/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "estimate/common/temporary.h"

namespace mrloc {

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo)) hi = lo + 1;
  const double mag = std::pow(10, std::floor(std::log10((hi - lo) / std::max(1, target))));
  // The 1, 2 or 5 × 10^n step whose tick count is closest to the target.
  double step = mag, best = std::numeric_limits<double>::infinity();
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    const double count = std::ceil(hi / (m * mag) - 1e-9) - std::floor(lo / (m * mag) + 1e-9) + 1;
    if (std::abs(count - target) < best) best = std::abs(count - target), step = m * mag;
  }
  std::vector<double> ticks;
  const double first = std::floor(lo / step + 1e-9) * step, last = std::ceil(hi / step - 1e-9) * step;
  for (double t = first; t <= last + 1e-9 * step; t += step) ticks.push_back(std::abs(t) < 1e-12 * step ? 0 : t);
  return ticks;
}

namespace {

// A colour-blind-safe palette (Okabe & Ito 2008), as BGR; yellow last (faint on white).
const cv::Scalar kColours[] = {{178, 114, 0}, {0, 94, 213},  {115, 158, 0}, {167, 121, 204},
                               {233, 180, 86}, {0, 159, 230}, {0, 0, 0},     {66, 228, 240}};

std::string TickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void WriteLinePlot(const std::filesystem::path& path, const std::vector<PlotSeries>& series,
                   const PlotOptions& o) {
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = 0, ymax = -xmin;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      xmin = std::min(xmin, s.x[i]), xmax = std::max(xmax, s.x[i]);
      ymin = std::min(ymin, s.y[i]), ymax = std::max(ymax, s.y[i]);
    }
  }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymax = 1;
  const std::vector<double> xt = NiceTicks(xmin, xmax), yt = NiceTicks(ymin, ymax);
  xmin = xt.front(), xmax = xt.back();
  ymin = yt.front(), ymax = yt.back();

  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 90, right = 30, top = 50, bottom = 70;
  const cv::Rect area(left, top, o.width - left - right, o.height - top - bottom);
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(area.x + (x - xmin) / (xmax - xmin) * area.width)),
                     static_cast<int>(std::lround(area.y + area.height - (y - ymin) / (ymax - ymin) * area.height)));
  };
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  for (double t : xt) {
    cv::line(img, px(t, ymin), px(t, ymax), grid, 1);
    const std::string s = TickLabel(t);
    const cv::Size sz = cv::getTextSize(s, font, 0.45, 1, nullptr);
    cv::putText(img, s, px(t, ymin) + cv::Point(-sz.width / 2, 20), font, 0.45, ink, 1, cv::LINE_AA);
  }
  for (double t : yt) {
    cv::line(img, px(xmin, t), px(xmax, t), grid, 1);
    const std::string s = TickLabel(t);
    const cv::Size sz = cv::getTextSize(s, font, 0.45, 1, nullptr);
    cv::putText(img, s, px(xmin, t) + cv::Point(-sz.width - 8, sz.height / 2), font, 0.45, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, ink, 1);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const cv::Scalar c = kColours[s % std::size(kColours)];
    std::vector<cv::Point> line;
    auto flush = [&] {
      if (line.size() > 1) cv::polylines(img, line, false, c, 2, cv::LINE_AA);
      line.clear();
    };
    for (std::size_t i = 0; i < series[s].x.size(); ++i) {
      if (std::isfinite(series[s].y[i])) line.push_back(px(series[s].x[i], series[s].y[i]));
      else flush();
    }
    flush();
  }
  // Title, axis labels, legend (top left inside the axes).
  cv::putText(img, o.title, {left, 32}, font, 0.65, ink, 1, cv::LINE_AA);
  const cv::Size xl = cv::getTextSize(o.x_label, font, 0.55, 1, nullptr);
  cv::putText(img, o.x_label, {area.x + area.width / 2 - xl.width / 2, o.height - 22}, font, 0.55, ink, 1, cv::LINE_AA);
  cv::Mat ylab(30, std::max(1, cv::getTextSize(o.y_label, font, 0.55, 1, nullptr).width + 10), CV_8UC3,
               cv::Scalar(255, 255, 255));
  cv::putText(ylab, o.y_label, {5, 21}, font, 0.55, ink, 1, cv::LINE_AA);
  cv::rotate(ylab, ylab, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int yy = std::max(0, area.y + area.height / 2 - ylab.rows / 2);
  if (yy + ylab.rows <= img.rows) ylab.copyTo(img(cv::Rect(8, yy, ylab.cols, ylab.rows)));
  int ly = area.y + 22;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const cv::Scalar c = kColours[s % std::size(kColours)];
    cv::line(img, {area.x + 12, ly - 5}, {area.x + 42, ly - 5}, c, 2, cv::LINE_AA);
    cv::putText(img, series[s].label, {area.x + 50, ly}, font, 0.5, ink, 1, cv::LINE_AA);
    ly += 22;
  }
  // Atomic: encode, then write through the temp-and-rename path.
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) throw std::runtime_error(path.string() + ": PNG encoding failed");
  std::filesystem::create_directories(path.parent_path().empty() ? "." : path.parent_path());
  Temporary tmp(path);
  {
    std::FILE* f = std::fopen(tmp.path().c_str(), "wb");
    if (!f) throw std::runtime_error(path.string() + ": cannot open for writing");
    const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error(path.string() + ": write failed");
  }
  tmp.Commit();
}

}  // namespace mrloc
