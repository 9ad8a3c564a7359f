#include "evaluate/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <thread>

#include "datasets/io/csv.h"
#include "estimate/common/temporary.h"

extern char** environ;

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
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kLegendScale = 0.5;
constexpr int kLeft = 90, kTop = 50, kBottom = 70, kRight = 30;

cv::Scalar ColourOf(const PlotSeries& s, std::size_t index) {
  const std::size_t i = s.colour >= 0 ? static_cast<std::size_t>(s.colour) : index;
  return kColours[i % std::size(kColours)];
}

std::string TickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

int LegendWidth(const std::vector<PlotSeries>& series, int width) {
  int w = 0;
  for (const auto& s : series)
    if (!s.label.empty()) w = std::max(w, cv::getTextSize(s.label, kFont, kLegendScale, 1, nullptr).width);
  return w == 0 ? 0 : std::min(w + 62, width / 3);
}

// Steps of 8 px drawn, 6 px not, along a polyline.
void DashedPolyline(cv::Mat& img, const std::vector<cv::Point>& line, const cv::Scalar& c) {
  double phase = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const cv::Point2d a = line[i - 1], b = line[i];
    const double len = cv::norm(b - a);
    for (double s = 0; s < len;) {
      const double period = std::fmod(phase + s, 14.0);
      const double run = period < 8 ? 8 - period : 14 - period;
      const double e = std::min(len, s + run);
      if (period < 8) cv::line(img, a + (b - a) * (s / len), a + (b - a) * (e / len), c, 2, cv::LINE_AA);
      s = e;
    }
    phase = std::fmod(phase + len, 14.0);
  }
}

std::string GnuplotString(const std::string& s) {  // single-quoted: only ' needs doubling
  std::string out = "'";
  for (const char ch : s) out += ch == '\'' ? std::string("''") : std::string(1, ch);
  return out + "'";
}

std::string GnuplotColour(const cv::Scalar& bgr) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(bgr[2]), static_cast<int>(bgr[1]),
                static_cast<int>(bgr[0]));
  return buf;
}

// Runs `gnuplot script`; false if gnuplot cannot be run or fails.
bool RunGnuplot(const std::filesystem::path& script) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::string prog = "gnuplot", arg = script.string();
  char* argv[] = {prog.data(), arg.data(), nullptr};
  // SOURCE_DATE_EPOCH: cairo then writes no creation time into the PDF, so that a figure's bytes
  // depend on its data only (resumed and MPI runs are compared byte for byte).
  std::vector<std::string> env_text = {"SOURCE_DATE_EPOCH=0"};
  for (char** e = environ; *e; ++e)
    if (std::string_view(*e).substr(0, 18) != "SOURCE_DATE_EPOCH=") env_text.emplace_back(*e);
  std::vector<char*> env;
  for (auto& e : env_text) env.push_back(e.data());
  env.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return false;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  // 127: not found by the child. Another failure leaves the .gp to rerun by hand, and no vector
  // figure: a figure is never worth a command's failure.
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

PlotArea LayoutPlot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  double ymin = o.equal_axes ? std::numeric_limits<double>::infinity() : 0, ymax = -std::numeric_limits<double>::infinity();
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i)
      for (const std::vector<double>* v : {&s.y, &s.lo, &s.hi})
        if (i < v->size() && std::isfinite((*v)[i]) && std::isfinite(s.x[i])) {
          xmin = std::min(xmin, s.x[i]), xmax = std::max(xmax, s.x[i]);
          ymin = std::min(ymin, (*v)[i]), ymax = std::max(ymax, (*v)[i]);
        }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  PlotArea a;
  a.x = kLeft;
  a.y = kTop;
  a.width = std::max(10, o.width - kLeft - kRight - LegendWidth(series, o.width));
  a.height = std::max(10, o.height - kTop - kBottom);
  const auto rows = std::count_if(series.begin(), series.end(), [](const PlotSeries& s) { return !s.label.empty(); });
  if (rows > 1) a.legend_pitch = std::clamp(static_cast<int>((o.height - 6 - (a.y + 12)) / (rows - 1)), 8, 22);
  if (!o.equal_axes) {
    if (o.y_cap > 0) ymax = std::min(ymax, o.y_cap);
    const std::vector<double> xt = NiceTicks(xmin, xmax), yt = NiceTicks(ymin, ymax);
    a.xmin = xt.front(), a.xmax = xt.back(), a.ymin = yt.front(), a.ymax = yt.back();
    return a;
  }
  // One metre per the same pixels on both axes, 5 % margin, centred on the data.
  const double span = std::max({xmax - xmin, ymax - ymin, 1e-9}) * 0.05;
  xmin -= span, xmax += span, ymin -= span, ymax += span;
  const double u = std::max((xmax - xmin) / a.width, (ymax - ymin) / a.height);
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  a.xmin = cx - 0.5 * u * a.width, a.xmax = cx + 0.5 * u * a.width;
  a.ymin = cy - 0.5 * u * a.height, a.ymax = cy + 0.5 * u * a.height;
  return a;
}

std::string GnuplotScript(const std::vector<PlotSeries>& series, const PlotOptions& o, const std::string& svg,
                          const std::string& pdf) {
  std::ostringstream g;
  g.precision(10);
  g << "# mrloc figure (evaluate/plot.h): gnuplot this file to redraw " << svg << " and " << pdf << ".\n";
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& p = series[s];
    g << "$s" << s << " << EOD\n";
    const bool band = p.lo.size() == p.x.size() && p.hi.size() == p.x.size() && !p.x.empty();
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      if (!std::isfinite(p.y[i])) {
        g << "\n";  // a blank line breaks the line
        continue;
      }
      g << p.x[i] << ' ' << p.y[i];
      if (band) g << ' ' << (std::isfinite(p.lo[i]) ? p.lo[i] : p.y[i]) << ' ' << (std::isfinite(p.hi[i]) ? p.hi[i] : p.y[i]);
      g << '\n';
    }
    g << "EOD\n";
  }
  g << "set title " << GnuplotString(o.title) << " noenhanced\n"
    << "set xlabel " << GnuplotString(o.x_label) << " noenhanced\n"
    << "set ylabel " << GnuplotString(o.y_label) << " noenhanced\n"
    << "set key outside right top vertical Left reverse noenhanced\n"
    << "set grid lc rgb '#e0e0e0'\nset border lc rgb '#282828'\n";
  // The PNG's ranges (LayoutPlot), so that the figures agree and a series without one finite
  // point (a std of one trial) is no error.
  const PlotArea a = LayoutPlot(series, o);
  g << "set xrange [" << a.xmin << ":" << a.xmax << "]\nset yrange [" << a.ymin << ":" << a.ymax << "]\n";
  if (o.equal_axes) g << "set size ratio -1\n";
  std::string plot;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& p = series[s];
    if (std::none_of(p.y.begin(), p.y.end(), [](double v) { return std::isfinite(v); })) continue;
    plot += plot.empty() ? "plot " : ", \\\n     ";
    const std::string c = GnuplotColour(ColourOf(p, s));
    if (p.lo.size() == p.x.size() && !p.x.empty())
      plot += "$s" + std::to_string(s) + " using 1:3:4 with filledcurves fc rgb '" + c +
              "' fs transparent solid 0.2 noborder notitle, \\\n     ";
    plot += "$s" + std::to_string(s) + " using 1:2 with lines lw 2 lc rgb '" + c + "' dt " +
            (p.style == LineStyle::kDashed ? "2" : "1") + (p.label.empty() ? " notitle" : " title " + GnuplotString(p.label));
  }
  plot += plot.empty() ? "plot 1/0 notitle\n" : "\n";
  g << "set terminal svg size " << o.width << "," << o.height << " dynamic font 'Sans,12' background '#ffffff'\n"
    << "set output " << GnuplotString(svg) << "\n"
    << plot
    << "set terminal pdfcairo size " << o.width / 150.0 << "in," << o.height / 150.0 << "in font 'Sans,8'\n"
    << "set output " << GnuplotString(pdf) << "\nreplot\nset output\n";
  return g.str();
}

bool WriteLinePlot(const std::filesystem::path& path, const std::vector<PlotSeries>& series, const PlotOptions& o) {
  const PlotArea a = LayoutPlot(series, o);
  cv::Mat img(o.height, o.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect area(a.x, a.y, a.width, a.height);
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(area.x + (x - a.xmin) / (a.xmax - a.xmin) * area.width)),
                     static_cast<int>(std::lround(area.y + area.height - (y - a.ymin) / (a.ymax - a.ymin) * area.height)));
  };
  const cv::Scalar grid(225, 225, 225), ink(40, 40, 40);
  const auto inside = [](double t, double lo, double hi) { return t >= lo - 1e-9 * (hi - lo) && t <= hi + 1e-9 * (hi - lo); };
  for (double t : NiceTicks(a.xmin, a.xmax)) {
    if (!inside(t, a.xmin, a.xmax)) continue;
    cv::line(img, px(t, a.ymin), px(t, a.ymax), grid, 1);
    const std::string s = TickLabel(t);
    const cv::Size sz = cv::getTextSize(s, kFont, 0.45, 1, nullptr);
    cv::putText(img, s, px(t, a.ymin) + cv::Point(-sz.width / 2, 20), kFont, 0.45, ink, 1, cv::LINE_AA);
  }
  for (double t : NiceTicks(a.ymin, a.ymax)) {
    if (!inside(t, a.ymin, a.ymax)) continue;
    cv::line(img, px(a.xmin, t), px(a.xmax, t), grid, 1);
    const std::string s = TickLabel(t);
    const cv::Size sz = cv::getTextSize(s, kFont, 0.45, 1, nullptr);
    cv::putText(img, s, px(a.xmin, t) + cv::Point(-sz.width - 8, sz.height / 2), kFont, 0.45, ink, 1, cv::LINE_AA);
  }
  // Bands first, translucent, so every line stays visible.
  for (std::size_t s = 0; s < series.size(); ++s) {
    const PlotSeries& p = series[s];
    if (p.lo.size() != p.x.size() || p.hi.size() != p.x.size()) continue;
    std::vector<cv::Point> poly;
    for (std::size_t i = 0; i < p.x.size(); ++i)
      if (std::isfinite(p.hi[i])) poly.push_back(px(p.x[i], p.hi[i]));
    for (std::size_t i = p.x.size(); i-- > 0;)
      if (std::isfinite(p.lo[i])) poly.push_back(px(p.x[i], p.lo[i]));
    if (poly.size() < 3) continue;
    cv::Mat overlay = img.clone();
    cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{poly}, ColourOf(p, s), cv::LINE_AA);
    cv::addWeighted(overlay, 0.2, img, 0.8, 0, img);
  }
  cv::Mat clip = img(area).clone();  // lines stay inside the axes
  for (std::size_t s = 0; s < series.size(); ++s) {
    const cv::Scalar c = ColourOf(series[s], s);
    std::vector<cv::Point> line;
    auto flush = [&] {
      for (auto& q : line) q -= cv::Point(area.x, area.y);
      if (line.size() > 1) {
        if (series[s].style == LineStyle::kDashed) DashedPolyline(clip, line, c);
        else cv::polylines(clip, line, false, c, 2, cv::LINE_AA);
      }
      line.clear();
    };
    for (std::size_t i = 0; i < series[s].x.size(); ++i) {
      if (std::isfinite(series[s].y[i])) line.push_back(px(series[s].x[i], series[s].y[i]));
      else flush();
    }
    flush();
  }
  clip.copyTo(img(area));
  cv::rectangle(img, area, ink, 1);
  // Title, axis labels, and the legend right of the axes.
  cv::putText(img, o.title, {kLeft, 32}, kFont, 0.65, ink, 1, cv::LINE_AA);
  const cv::Size xl = cv::getTextSize(o.x_label, kFont, 0.55, 1, nullptr);
  cv::putText(img, o.x_label, {area.x + area.width / 2 - xl.width / 2, o.height - 22}, kFont, 0.55, ink, 1, cv::LINE_AA);
  cv::Mat ylab(30, std::max(1, cv::getTextSize(o.y_label, kFont, 0.55, 1, nullptr).width + 10), CV_8UC3,
               cv::Scalar(255, 255, 255));
  cv::putText(ylab, o.y_label, {5, 21}, kFont, 0.55, ink, 1, cv::LINE_AA);
  cv::rotate(ylab, ylab, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int yy = std::max(0, area.y + area.height / 2 - ylab.rows / 2);
  if (yy + ylab.rows <= img.rows) ylab.copyTo(img(cv::Rect(8, yy, ylab.cols, ylab.rows)));
  int ly = area.y + 12;
  const int lx = area.x + area.width + 12;
  const int pitch = a.legend_pitch;
  const double text_scale = kLegendScale * std::min(1.0, pitch / 22.0);
  for (std::size_t s = 0; s < series.size(); ++s) {
    if (series[s].label.empty()) continue;
    const cv::Scalar c = ColourOf(series[s], s);
    if (series[s].style == LineStyle::kDashed) DashedPolyline(img, {{lx, ly - 5}, {lx + 40, ly - 5}}, c);
    else cv::line(img, {lx, ly - 5}, {lx + 40, ly - 5}, c, 2, cv::LINE_AA);
    cv::putText(img, series[s].label, {lx + 48, ly}, kFont, text_scale, ink, 1, cv::LINE_AA);
    ly += pitch;
  }
  // Atomic: encode, then write through the temp-and-rename path.
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) throw std::runtime_error(path.string() + ": PNG encoding failed");
  WriteFileAtomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  // The script with its final names, then a run of it that writes temporaries, renamed in place.
  std::filesystem::path svg = path, pdf = path, gp = path;
  svg.replace_extension(".svg");
  pdf.replace_extension(".pdf");
  gp.replace_extension(".gp");
  WriteFileAtomic(gp, GnuplotScript(series, o, svg.filename().string(), pdf.filename().string()));
  Temporary tsvg(svg), tpdf(pdf), tgp(gp);
  tgp.Create([&] { std::ofstream(tgp.path()) << GnuplotScript(series, o, tsvg.path().string(), tpdf.path().string()); });
  if (!RunGnuplot(tgp.path())) return false;
  {  // cairo 1.16 stamps the PDF with the time: set it to the epoch, same length, so the xref holds
    std::ifstream in(tpdf.path(), std::ios::binary);
    std::string pdf_bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string key = "/CreationDate (D:";
    if (const std::size_t at = pdf_bytes.find(key); at != std::string::npos) {
      for (std::size_t i = at + key.size(); i < pdf_bytes.size() && i < at + key.size() + 14; ++i)
        if (std::isdigit(static_cast<unsigned char>(pdf_bytes[i]))) pdf_bytes[i] = i < at + key.size() + 8 ? "19700101"[i - at - key.size()] : '0';
      std::ofstream(tpdf.path(), std::ios::binary | std::ios::trunc) << pdf_bytes;
    }
  }
  tsvg.Commit();
  tpdf.Commit();
  return true;
}

int WriteLinePlots(const std::vector<LinePlot>& plots, int jobs) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min<std::size_t>(plots.size(), jobs > 0 ? static_cast<std::size_t>(jobs) : cores);
  std::atomic<std::size_t> next{0};
  std::atomic<int> vector{0};
  std::vector<std::exception_ptr> errors(plots.size());
  auto work = [&] {
    for (std::size_t i; (i = next++) < plots.size();) {
      try {
        if (WriteLinePlot(plots[i].path, plots[i].series, plots[i].options)) ++vector;
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return vector.load();
}

}  // namespace mrloc
