// Plots: nice ticks, and a PNG whose pixels show the series where it should be.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "common/test_util.h"
#include "evaluate/plot.h"

namespace mrloc {
namespace {

TEST(Plot, NiceTicks) {
  const auto t = NiceTicks(0, 1.37, 6);  // 0, 0.2, ..., 1.4 (8 ticks beat 0, 0.5, 1, 1.5)
  ASSERT_EQ(t.size(), 8u);
  EXPECT_NEAR(t.back(), 1.4, 1e-12);
  EXPECT_NEAR(t[3], 0.6, 1e-12);
  EXPECT_EQ(NiceTicks(0, 100, 5), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(NiceTicks(-3, 3, 6).front(), -3);
}

// A legend of more rows than fit at 22 px packs them closer, so that the last row's line is still
// drawn inside the figure; a short legend keeps 22 px.
TEST(Plot, ALongLegendStaysInsideTheFigure) {
  test::TempDir tmp;
  std::vector<PlotSeries> many;
  for (int i = 0; i < 40; ++i) many.push_back({"curve " + std::to_string(i), {0, 1}, {1.0 * i, 1.0 * i}});
  const PlotOptions o{"title", "x", "y", 900, 560};
  EXPECT_EQ(LayoutPlot({many[0], many[1], many[2]}, o).legend_pitch, 22);
  const PlotArea a = LayoutPlot(many, o);
  EXPECT_LT(a.legend_pitch, 22);
  const int last_y = a.y + 12 + 39 * a.legend_pitch - 5;  // the last row's line
  ASSERT_LT(last_y, o.height);
  WriteLinePlot(tmp / "p.png", many, o);
  const cv::Mat img = cv::imread((tmp / "p.png").string());
  ASSERT_FALSE(img.empty());
  const cv::Vec3b px = img.at<cv::Vec3b>(last_y, a.x + a.width + 12 + 20);
  EXPECT_NE(px, cv::Vec3b(255, 255, 255));
}

TEST(Plot, DrawsTheSeriesOnItsLine) {
  test::TempDir tmp;
  PlotSeries s{"y = x", {}, {}};
  for (int i = 0; i <= 100; ++i) s.x.push_back(i), s.y.push_back(i);
  PlotSeries gap{"gap", {0, 50, 100}, {10, std::nan(""), 10}};
  const PlotOptions o{"title", "step k", "bias [m]", 900, 560};
  WriteLinePlot(tmp / "p.png", {s, gap}, o);
  const cv::Mat img = cv::imread((tmp / "p.png").string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 560);
  // The first series' colour (Okabe–Ito blue, BGR 178,114,0) crosses the middle column of the
  // axes at y = 50 of the axis range 0..100 (NiceTicks), i.e. half-way up the plot area.
  const PlotArea a = LayoutPlot({s, gap}, o);
  EXPECT_EQ(a.ymax, 100);
  const int cx = a.x + a.width / 2, area_top = a.y, area_h = a.height;
  int row = -1;
  for (int y = area_top; y < area_top + area_h; ++y) {
    const cv::Vec3b p = img.at<cv::Vec3b>(y, cx);
    if (std::abs(p[0] - 178) < 40 && std::abs(p[1] - 114) < 40 && p[2] < 60) row = y;
  }
  EXPECT_NEAR(row, area_top + area_h / 2, 3);
  // Not a blank image: legend and title ink.
  int dark = 0;
  for (int y = 0; y < 45; ++y) for (int x = 0; x < 400; ++x) dark += img.at<cv::Vec3b>(y, x)[0] < 100;
  EXPECT_GT(dark, 20);
}

bool Near(const cv::Vec3b& p, int b, int g, int r, int tol = 40) {
  return std::abs(p[0] - b) < tol && std::abs(p[1] - g) < tol && std::abs(p[2] - r) < tol;
}

// The legend sits right of the axes: a series through the axes' top-left corner, where a legend
// inside would be, is drawn there, and the legend's labels are right of the axes.
TEST(Plot, TheLegendCoversNoData) {
  test::TempDir tmp;
  PlotSeries s{"a long label for the legend", {0, 100}, {100, 0}};
  const PlotOptions o{"t", "x", "y", 900, 560};
  WriteLinePlot(tmp / "p.png", {s}, o);
  const cv::Mat img = cv::imread((tmp / "p.png").string());
  const PlotArea a = LayoutPlot({s}, o);
  EXPECT_LT(a.x + a.width, 900 - 200);  // room for the legend
  int hits = 0;
  for (int x = a.x + 5; x < a.x + 60; ++x)
    for (int y = a.y; y < a.y + 60; ++y) hits += Near(img.at<cv::Vec3b>(y, x), 178, 114, 0);
  EXPECT_GT(hits, 40);
  int legend_ink = 0;
  for (int x = a.x + a.width + 2; x < 900; ++x)
    for (int y = a.y; y < a.y + 30; ++y) legend_ink += img.at<cv::Vec3b>(y, x)[0] < 100;
  EXPECT_GT(legend_ink, 50);
}

// A band from lo to hi is tinted with its series' colour at 20 %, and nothing outside it is.
TEST(Plot, ABandShadesTheIntervalOnly) {
  test::TempDir tmp;
  PlotSeries s{"mean", {0, 100}, {50, 50}};
  s.lo = {40, 40};
  s.hi = {60, 60};
  const PlotOptions o{"t", "x", "y", 900, 560};
  WriteLinePlot(tmp / "p.png", {s}, o);
  const cv::Mat img = cv::imread((tmp / "p.png").string());
  const PlotArea a = LayoutPlot({s}, o);
  ASSERT_EQ(a.ymax, 60);
  const auto row = [&](double y) { return static_cast<int>(std::lround(a.y + a.height - y / a.ymax * a.height)); };
  const int cx = a.x + a.width / 3;
  // 0.8·white + 0.2·(178, 114, 0) = (240, 227, 204) in BGR.
  EXPECT_TRUE(Near(img.at<cv::Vec3b>(row(45), cx), 240, 227, 204, 6)) << img.at<cv::Vec3b>(row(45), cx);
  EXPECT_TRUE(Near(img.at<cv::Vec3b>(row(55), cx), 240, 227, 204, 6));
  EXPECT_TRUE(Near(img.at<cv::Vec3b>(row(25), cx), 255, 255, 255, 2)) << img.at<cv::Vec3b>(row(25), cx);  // off the grid
}

TEST(Plot, EqualAxesGiveAMetreTheSameLengthOnBoth) {
  PlotSeries s{"path", {0, 10, 10}, {0, 0, 2}};
  PlotOptions o{"t", "x (m)", "y (m)", 900, 560};
  o.equal_axes = true;
  const PlotArea a = LayoutPlot({s}, o);
  EXPECT_NEAR((a.xmax - a.xmin) / a.width, (a.ymax - a.ymin) / a.height, 1e-12);
  EXPECT_LE(a.xmin, 0);
  EXPECT_GE(a.xmax, 10);
  EXPECT_LT(a.ymin, 0);  // no forced 0 baseline, centred on the data
  o.equal_axes = false;
  EXPECT_EQ(LayoutPlot({s}, o).ymin, 0);  // error plots start at 0
}

// A cap ends the y axis below a line that would otherwise set it; a cap above the data changes
// nothing.
TEST(Plot, YCapEndsTheAxisBelowAnOutlyingLine) {
  PlotSeries band{"band", {0, 10}, {7, 7}}, wild{"overconfident", {0, 10}, {0, 5000}};
  PlotOptions o{"t", "k", "NEES", 900, 560};
  EXPECT_GE(LayoutPlot({band, wild}, o).ymax, 5000);
  o.y_cap = 28;
  const PlotArea a = LayoutPlot({band, wild}, o);
  EXPECT_GE(a.ymax, 28);
  EXPECT_LT(a.ymax, 50);
  o.y_cap = 1e6;
  EXPECT_EQ(LayoutPlot({band, wild}, o).ymax, LayoutPlot({band, wild}, PlotOptions{"t", "k", "NEES", 900, 560}).ymax);
}

// The vector figures: the gnuplot script carries the data, the band, the dash and the axes'
// ratio; gnuplot turns it into an SVG and a PDF whose bytes do not depend on when they were drawn.
TEST(Plot, VectorFiguresComeFromTheGnuplotScript) {
  test::TempDir tmp;
  PlotSeries s{"it's a label", {0, 1, 2}, {1, 2, 3}};
  s.lo = {0.5, 1.5, 2.5};
  s.hi = {1.5, 2.5, 3.5};
  PlotSeries bound{"bound", {0, 2}, {4, 4}};
  bound.style = LineStyle::kDashed;
  PlotOptions o{"a \"title\"", "x", "y", 900, 560};
  o.equal_axes = true;
  const std::string gp = GnuplotScript({s, bound}, o, "f.svg", "f.pdf");
  EXPECT_NE(gp.find("$s0 << EOD\n0 1 0.5 1.5\n1 2 1.5 2.5\n2 3 2.5 3.5\nEOD"), std::string::npos) << gp;
  EXPECT_NE(gp.find("with filledcurves"), std::string::npos);
  EXPECT_NE(gp.find("dt 2 title 'bound'"), std::string::npos);
  EXPECT_NE(gp.find("title 'it''s a label'"), std::string::npos);
  EXPECT_NE(gp.find("set size ratio -1"), std::string::npos);
  EXPECT_NE(gp.find("set key outside"), std::string::npos);
  ASSERT_TRUE(WriteLinePlot(tmp / "f.png", {s, bound}, o)) << "gnuplot not found (scripts/install-deps.sh installs it)";
  EXPECT_EQ(test::ReadText(tmp / "f.gp"), gp);
  const std::string svg = test::ReadText(tmp / "f.svg"), pdf = test::ReadText(tmp / "f.pdf");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("it's a label"), std::string::npos);
  EXPECT_NE(svg.find("<path"), std::string::npos);
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_NE(pdf.find("/CreationDate (D:19700101000000"), std::string::npos);
  ASSERT_TRUE(WriteLinePlot(tmp / "g.png", {s, bound}, o));
  EXPECT_EQ(test::ReadText(tmp / "g.pdf"), pdf);
  EXPECT_FALSE(std::filesystem::exists(tmp / ("f.gp.tmp." + std::to_string(::getpid()))));
  // A series without a finite point (the std of one trial) is left out, not an error.
  const PlotSeries none{"none", {0, 1}, {std::nan(""), std::nan("")}};
  EXPECT_TRUE(WriteLinePlot(tmp / "h.png", {none}, {"t", "k", "std", 900, 560}));
  EXPECT_TRUE(WriteLinePlot(tmp / "i.png", {s, none}, o));
}

// WriteLinePlots draws figures side by side: each equals the one WriteLinePlot draws alone (the
// PDFs, SVGs and PNGs byte for byte), for 1 and 3 jobs; a figure that cannot be written throws
// after the others are written.
TEST(Plot, FiguresDrawnSideBySideEqualFiguresDrawnAlone) {
  test::TempDir tmp;
  std::vector<LinePlot> plots;
  for (int i = 0; i < 5; ++i) {
    PlotSeries s{"curve " + std::to_string(i), {0, 1, 2}, {1.0 * i, 2, 3}};
    plots.push_back({tmp / ("p" + std::to_string(i) + ".png"), {s}, {"figure " + std::to_string(i), "k", "y", 900, 560}});
  }
  for (const LinePlot& p : plots) {
    std::filesystem::path alone = p.path;
    alone.replace_filename("alone-" + p.path.filename().string());
    ASSERT_TRUE(WriteLinePlot(alone, p.series, p.options)) << "gnuplot not found (scripts/install-deps.sh installs it)";
  }
  for (const int jobs : {1, 3}) {
    EXPECT_EQ(WriteLinePlots(plots, jobs), 5);
    for (const LinePlot& p : plots)
      for (const char* ext : {".png", ".svg", ".pdf"}) {
        std::filesystem::path a = p.path, b = p.path;
        a.replace_extension(ext);
        b.replace_filename("alone-" + p.path.filename().string());
        b.replace_extension(ext);
        EXPECT_EQ(test::ReadText(a), test::ReadText(b)) << a << " jobs " << jobs;
      }
  }
  std::vector<LinePlot> with_bad = plots;
  with_bad.insert(with_bad.begin() + 1, LinePlot{tmp / "alone-p0.png" / "x.png", plots[0].series, plots[0].options});  // under a file
  for (const LinePlot& p : plots) std::filesystem::remove(p.path);
  EXPECT_ANY_THROW(WriteLinePlots(with_bad, 2));
  for (const LinePlot& p : plots) EXPECT_TRUE(std::filesystem::exists(p.path)) << p.path;
}

}  // namespace
}  // namespace mrloc
