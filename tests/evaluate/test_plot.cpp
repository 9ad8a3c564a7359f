// Plots: nice ticks, and a PNG whose pixels show the series where it should be.
#include <gtest/gtest.h>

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

TEST(Plot, DrawsTheSeriesOnItsLine) {
  test::TempDir tmp;
  PlotSeries s{"y = x", {}, {}};
  for (int i = 0; i <= 100; ++i) s.x.push_back(i), s.y.push_back(i);
  PlotSeries gap{"gap", {0, 50, 100}, {10, std::nan(""), 10}};
  WriteLinePlot(tmp / "p.png", {s, gap}, {"title", "step k", "bias [m]", 900, 560});
  const cv::Mat img = cv::imread((tmp / "p.png").string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  EXPECT_EQ(img.rows, 560);
  // The first series' colour (Okabe–Ito blue, BGR 178,114,0) crosses the middle column of the
  // axes at y = 50 of the axis range 0..100 (NiceTicks), i.e. half-way up the plot area.
  const int cx = 90 + (900 - 90 - 30) / 2, area_top = 50, area_h = 560 - 50 - 70;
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

}  // namespace
}  // namespace mrloc
