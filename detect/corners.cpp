#include "detect/corners.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Eigenvalues>

#include "estimate/common/error.h"

namespace mrloc {
namespace {

using Vec2 = Eigen::Vector2d;

double Sample(const cv::Mat& g, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= g.cols || y0 + 1 >= g.rows) return -1;
  const double fx = x - x0, fy = y - y0;
  const uint8_t* r0 = g.ptr<uint8_t>(y0);
  const uint8_t* r1 = g.ptr<uint8_t>(y0 + 1);
  return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

// A line n·p = c with unit normal n, fitted to points (total least squares).
struct Line {
  Vec2 n;
  double c;
};

std::optional<Line> FitLine(const std::vector<Vec2>& pts) {
  if (pts.size() < 2) return std::nullopt;
  Vec2 mean = Vec2::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) S += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
  const Vec2 n = es.eigenvectors().col(0);  // smallest eigenvalue: the normal
  return Line{n, n.dot(mean)};
}

std::optional<Vec2> Intersect(const Line& a, const Line& b) {
  Eigen::Matrix2d A;
  A.row(0) = a.n.transpose();
  A.row(1) = b.n.transpose();
  const double det = A.determinant();
  if (std::abs(det) < 1e-6) return std::nullopt;
  return A.inverse() * Vec2(a.c, b.c);
}

// Edge points (image pixels) along the edge from corner a to corner b; the dark side is toward
// `inside`. half_width: how far across the edge the profile reaches, in pixels.
std::vector<Vec2> EdgePoints(const cv::Mat& g, const Vec2& a, const Vec2& b, const Vec2& inside,
                             double half_width, double min_contrast) {
  std::vector<Vec2> out;
  const Vec2 d = b - a;
  const double L = d.norm();
  if (L < 4) return out;
  const Vec2 u = d / L;
  Vec2 n(-u.y(), u.x());
  if (n.dot(inside - a) < 0) n = -n;  // n points into the tag (dark side)
  // Samples 2 px apart along the edge, so that no two share a pixel: independent noise.
  const int count = std::max(5, static_cast<int>(L * 0.7 / 2.0));
  const double step = 0.25;
  const int m = static_cast<int>(std::round(half_width / step));
  std::vector<double> prof(2 * m + 1);
  for (int i = 0; i < count; ++i) {
    const double t = 0.15 + 0.7 * (i + 0.5) / count;
    const Vec2 p = a + t * d;
    bool ok = true;
    for (int j = -m; j <= m; ++j) {
      const Vec2 q = p + (j * step) * n;
      prof[j + m] = Sample(g, q.x(), q.y());
      if (prof[j + m] < 0) { ok = false; break; }
    }
    if (!ok) continue;
    // Light side (outside, j < 0) and dark side (inside, j > 0) levels from the profile ends.
    const int e = std::max(1, m / 4);
    double light = 0, dark = 0;
    for (int j = 0; j < e; ++j) { light += prof[j]; dark += prof[2 * m - j]; }
    light /= e;
    dark /= e;
    if (std::abs(light - dark) < min_contrast) continue;  // reversed-border families: dark outside
    // Edge position by area: the profile's light fraction integrates to (edge − start). For an
    // area-sampled or symmetrically blurred straight edge this is exact, where a mid-grey crossing
    // of the bilinearly interpolated profile is biased by up to ~0.09 px.
    double area = 0;
    for (int j = 0; j < 2 * m; ++j) {
      const double f0 = (prof[j] - dark) / (light - dark), f1 = (prof[j + 1] - dark) / (light - dark);
      area += 0.5 * (f0 + f1) * step;
    }
    const double best = area - m * step;
    out.push_back(p + best * n);
  }
  return out;
}

}  // namespace

void CornerRefineOptions::Validate() const {
  if (!(max_shift_px > 0)) throw UsageError("corner refinement max_shift_px must be > 0");
  if (!(min_contrast >= 0)) throw UsageError("corner refinement min_contrast must be >= 0");
  if (min_edge_points < 2) throw UsageError("corner refinement min_edge_points must be >= 2");
}

TagObservation ObserveTag(const cv::Mat& grey, const TagDetection& det, const Undistorter& und,
                          const CornerRefineOptions& options) {
  TagObservation obs;
  obs.id = det.id;
  obs.decision_margin = det.decision_margin;
  obs.hamming = det.hamming;
  std::array<Vec2, 4> px = det.corners;
  if (options.enabled && grey.type() == CV_8UC1) {
    // Profile half-width: within the black border cell and the white quiet zone (one cell each;
    // tag36h11 has 8 cells across the border square). 0.6 cell, clamped to [1, 3] px.
    double side = 0;
    for (int k = 0; k < 4; ++k) side += (det.corners[(k + 1) % 4] - det.corners[k]).norm() / 4;
    const double half_width = std::clamp(0.6 * side / 8.0, 1.0, 3.0);
    std::array<Line, 4> lines;
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k) {
      const auto pts = EdgePoints(grey, det.corners[k], det.corners[(k + 1) % 4], det.centre, half_width,
                                  options.min_contrast);
      if (static_cast<int>(pts.size()) < options.min_edge_points) { ok = false; break; }
      obs.edges[k].ideal = und.Undistort(pts);
      const auto line = FitLine(obs.edges[k].ideal);
      if (!line) { ok = false; break; }
      lines[k] = *line;
      Eigen::Matrix2d J;
      und.Undistort(pts[pts.size() / 2], &J);
      obs.edges[k].whitening = 1.0 / (J.transpose() * line->n).norm();
    }
    std::array<Vec2, 4> ideal;
    for (int k = 0; k < 4 && ok; ++k) {
      // Corner k starts edge k and ends edge k-1.
      const auto c = Intersect(lines[(k + 3) % 4], lines[k]);
      if (!c) { ok = false; break; }
      ideal[k] = *c;
    }
    if (ok) {
      const auto raw_ideal = und.Undistort(std::vector<Vec2>(det.corners.begin(), det.corners.end()));
      for (int k = 0; k < 4; ++k)
        if ((ideal[k] - raw_ideal[k]).norm() > options.max_shift_px) ok = false;
    }
    if (ok) {
      obs.refined = true;
      for (int k = 0; k < 4; ++k) {
        obs.ideal[k] = ideal[k];
        und.Undistort(px[k], &obs.J_ideal_px[k]);
      }
      return obs;
    }
  }
  for (auto& e : obs.edges) e = EdgeSamples{};
  for (int k = 0; k < 4; ++k) obs.ideal[k] = und.Undistort(px[k], &obs.J_ideal_px[k]);
  return obs;
}

}  // namespace mrloc
