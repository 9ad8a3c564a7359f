#include "datasets/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "detect/apriltag.h"
#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

cv::Matx33d CameraMatrix(const PinholeCamera& c) {
  return cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

// A quad in the camera frame, ready for ray casting.
struct CamQuad {
  Vec3 o, ex, ey, n;
  double half_w, half_h;
  const cv::Mat* texture;
  int x0, y0, x1, y1;  // pixel bounding box (inclusive), clipped to the image
};

// What one ray hits: quad index (-1 = background) and texel.
struct Hit {
  int quad = -1;
  int texel = -1;
  double value = 0;
  bool operator==(const Hit& o) const { return quad == o.quad && texel == o.texel; }
};

Hit Cast(const std::vector<CamQuad>& quads, double x, double y, double background) {
  Hit best;
  best.value = background;
  double best_t = std::numeric_limits<double>::infinity();
  const Vec3 d(x, y, 1.0);
  for (size_t q = 0; q < quads.size(); ++q) {
    const CamQuad& c = quads[q];
    const double denom = c.n.dot(d);
    if (!(denom < 0)) continue;  // seen from behind, or edge-on
    const double t = c.n.dot(c.o) / denom;
    if (!(t > 0) || t > best_t * (1 + 1e-9)) continue;  // ties: the later quad (a decal) wins
    const Vec3 r = t * d - c.o;
    const double u = c.ex.dot(r), v = c.ey.dot(r);
    if (std::abs(u) > c.half_w || std::abs(v) > c.half_h) continue;
    const cv::Mat& tex = *c.texture;
    const int col = std::clamp(static_cast<int>(std::floor((u / (2 * c.half_w) + 0.5) * tex.cols)), 0, tex.cols - 1);
    const int row = std::clamp(static_cast<int>(std::floor((0.5 - v / (2 * c.half_h)) * tex.rows)), 0, tex.rows - 1);
    best_t = t;
    best.quad = static_cast<int>(q);
    best.texel = row * tex.cols + col;
    best.value = tex.at<uint8_t>(row, col);
  }
  return best;
}

}  // namespace

std::vector<Eigen::Vector2d> ProjectPoints(const PinholeCamera& camera, const std::vector<Vec3>& p_cam) {
  std::vector<cv::Point3d> obj;
  obj.reserve(p_cam.size());
  for (const Vec3& p : p_cam) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> img;
  if (!obj.empty())
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), CameraMatrix(camera),
                      camera.distortion, img);
  std::vector<Eigen::Vector2d> out;
  out.reserve(img.size());
  for (const auto& q : img) out.emplace_back(q.x, q.y);
  return out;
}

Renderer::Renderer(const PinholeCamera& camera, int supersample)
    : camera_(camera), supersample_(supersample) {
  const std::string problem = camera.Problem();
  if (!problem.empty()) throw UsageError("renderer camera: " + problem);
  if (supersample < 1) throw UsageError("renderer supersample must be >= 1");
  const int W = camera.width + 1, H = camera.height + 1;
  std::vector<cv::Point2d> px;
  px.reserve(static_cast<size_t>(W) * H);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) px.emplace_back(c - 0.5, r - 0.5);
  std::vector<cv::Point2d> norm;
  if (camera.HasDistortion()) {
    cv::undistortPoints(px, norm, CameraMatrix(camera), camera.distortion, cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  } else {
    norm.reserve(px.size());
    for (const auto& p : px) norm.emplace_back((p.x - camera.cx) / camera.fx, (p.y - camera.cy) / camera.fy);
  }
  corner_rays_ = cv::Mat(H, W, CV_64FC2);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const auto& n = norm[static_cast<size_t>(r) * W + c];
      corner_rays_.at<cv::Vec2d>(r, c) = cv::Vec2d(n.x, n.y);
    }
}

cv::Mat Renderer::Render(const SE3& T_world_cam, const std::vector<TexturedQuad>& quads,
                         const ImageEffects& fx) const {
  const int W = camera_.width, H = camera_.height;
  const SE3 T_cam_world = T_world_cam.Inverse();
  std::vector<CamQuad> cq;
  // Pixels near a projected quad vertex are always supersampled: a vertex of a quad in front can
  // poke into a pixel whose four corners all see one texel behind it.
  std::vector<std::pair<int, int>> vertex_pixels;
  for (const TexturedQuad& q : quads) {
    MRLOC_CHECK(q.texture.type() == CV_8UC1 && !q.texture.empty(), "quad texture must be CV_8UC1");
    const SE3 T = T_cam_world * q.T_world_quad;
    const Mat3 R = T.rotation().matrix();
    CamQuad c{T.translation(), R.col(0), R.col(1), R.col(2), q.width / 2, q.height / 2, &q.texture, 0, 0, W - 1, H - 1};
    if (!(c.n.dot(c.o) < 0)) continue;  // camera behind the printed face
    // Pixel bounding box from the projected corners, with a margin for curved (distorted) edges.
    std::vector<Vec3> corners;
    bool all_front = true;
    for (int sx : {-1, 1})
      for (int sy : {-1, 1}) {
        const Vec3 p = c.o + sx * c.half_w * c.ex + sy * c.half_h * c.ey;
        if (!(p.z() > 1e-6)) all_front = false;
        corners.push_back(p);
      }
    if (all_front) {
      const auto uv = ProjectPoints(camera_, corners);
      for (const auto& p : uv)
        if (std::abs(p.x()) < 1e6 && std::abs(p.y()) < 1e6)
          vertex_pixels.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
      double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
      for (const auto& p : uv) {
        x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
        y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
      }
      const double margin = 2.0 + (camera_.HasDistortion() ? 0.05 * std::max(x1 - x0, y1 - y0) : 0.0);
      if (x1 + margin < -0.5 || y1 + margin < -0.5 || x0 - margin > W - 0.5 || y0 - margin > H - 0.5) continue;
      c.x0 = std::max(0, static_cast<int>(std::floor(x0 - margin)));
      c.y0 = std::max(0, static_cast<int>(std::floor(y0 - margin)));
      c.x1 = std::min(W - 1, static_cast<int>(std::ceil(x1 + margin)));
      c.y1 = std::min(H - 1, static_cast<int>(std::ceil(y1 + margin)));
    }
    cq.push_back(c);
  }

  cv::Mat img(H, W, CV_64FC1, cv::Scalar(fx.background));
  if (!cq.empty()) {
    int bx0 = W, by0 = H, bx1 = -1, by1 = -1;
    for (const auto& c : cq) {
      bx0 = std::min(bx0, c.x0); by0 = std::min(by0, c.y0);
      bx1 = std::max(bx1, c.x1); by1 = std::max(by1, c.y1);
    }
    // Hits at the pixel corners of the box; a pixel whose four corners hit one texel of one quad
    // is inside it (a texel maps to a convex region), else it is supersampled.
    const int cw = bx1 - bx0 + 2;
    std::vector<Hit> corner_hits(static_cast<size_t>(cw) * (by1 - by0 + 2));
    for (int r = by0; r <= by1 + 1; ++r)
      for (int c = bx0; c <= bx1 + 1; ++c) {
        const cv::Vec2d n = corner_rays_.at<cv::Vec2d>(r, c);
        corner_hits[static_cast<size_t>(r - by0) * cw + (c - bx0)] = Cast(cq, n[0], n[1], fx.background);
      }
    std::vector<uint8_t> forced(static_cast<size_t>(cw) * (by1 - by0 + 2), 0);
    for (const auto& [vx, vy] : vertex_pixels)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int c = vx + dx, r = vy + dy;
          if (c >= bx0 && c <= bx1 && r >= by0 && r <= by1) forced[static_cast<size_t>(r - by0) * cw + (c - bx0)] = 1;
        }
    const int ns = supersample_;
    for (int r = by0; r <= by1; ++r) {
      for (int c = bx0; c <= bx1; ++c) {
        const size_t i00 = static_cast<size_t>(r - by0) * cw + (c - bx0);
        const Hit& h00 = corner_hits[i00];
        const Hit& h01 = corner_hits[i00 + 1];
        const Hit& h10 = corner_hits[i00 + cw];
        const Hit& h11 = corner_hits[i00 + cw + 1];
        if (!forced[i00] && h00 == h01 && h00 == h10 && h00 == h11) {
          img.at<double>(r, c) = h00.value;
          continue;
        }
        const cv::Vec2d a = corner_rays_.at<cv::Vec2d>(r, c), b = corner_rays_.at<cv::Vec2d>(r, c + 1);
        const cv::Vec2d d = corner_rays_.at<cv::Vec2d>(r + 1, c), e = corner_rays_.at<cv::Vec2d>(r + 1, c + 1);
        double sum = 0;
        // A sheared n×n grid: n² distinct x and y offsets, so the coverage of an axis-aligned
        // edge is quantised to 1/n² of a pixel, not 1/n (0.008 px instead of 0.06 px at n = 8).
        for (int i = 0; i < ns; ++i) {
          for (int j = 0; j < ns; ++j) {
            const double fy = (i + (j + 0.5) / ns) / ns;
            const double fxx = (j + (i + 0.5) / ns) / ns;
            const cv::Vec2d p = (1 - fy) * ((1 - fxx) * a + fxx * b) + fy * ((1 - fxx) * d + fxx * e);
            sum += Cast(cq, p[0], p[1], fx.background).value;
          }
        }
        img.at<double>(r, c) = sum / (ns * ns);
      }
    }
  }
  for (const cv::Rect& occ : fx.occluders) {
    const cv::Rect clipped = occ & cv::Rect(0, 0, W, H);
    if (clipped.area() > 0) img(clipped).setTo(fx.occluder_value);
  }
  if (fx.gain != 1.0 || fx.offset != 0.0) img = img * fx.gain + fx.offset;
  if (fx.blur_sigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), fx.blur_sigma, fx.blur_sigma, cv::BORDER_REPLICATE);
  if (fx.noise_sigma > 0) {
    cv::Mat noise(H, W, CV_64FC1);
    cv::RNG rng(fx.seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, fx.noise_sigma);
    img += noise;
  }
  cv::Mat out;
  img.convertTo(out, CV_8UC1);  // rounds and saturates
  return out;
}

TexturedQuad TagQuad(const TagFamily& family, int id, double size, const SE3& T_world_tag) {
  TexturedQuad q;
  q.T_world_quad = T_world_tag;
  q.width = q.height = size * family.total_width() / family.width_at_border();
  q.texture = family.Bitmap(id);
  return q;
}

void AppendRobotTags(const TargetMap& map, const TagFamily& family, int robot,
                     const SE3& T_world_body, std::vector<TexturedQuad>* quads) {
  for (int id : map.TagsOf(robot)) {
    const TagSpec& t = *map.FindTag(id);
    quads->push_back(TagQuad(family, id, t.size, T_world_body * map.T_body_tag(t)));
  }
}

TexturedQuad ChessboardQuad(int cols, int rows, double square, const SE3& T_world_board) {
  MRLOC_CHECK(cols >= 2 && rows >= 2 && square > 0, "chessboard size");
  TexturedQuad q;
  q.T_world_quad = T_world_board;
  q.width = (cols + 3) * square;
  q.height = (rows + 3) * square;
  q.texture = cv::Mat(rows + 3, cols + 3, CV_8UC1, cv::Scalar(255));
  for (int r = 1; r <= rows + 1; ++r)
    for (int c = 1; c <= cols + 1; ++c)
      if ((r + c) % 2 == 0) q.texture.at<uint8_t>(r, c) = 0;
  return q;
}

Vec3 ChessboardCorner(int cols, int rows, double square, int i, int j) {
  return Vec3((2 + j - (cols + 3) / 2.0) * square, ((rows + 3) / 2.0 - (2 + i)) * square, 0.0);
}

TexturedQuad PlainQuad(double width, double height, double grey, const SE3& T_world_quad) {
  TexturedQuad q;
  q.T_world_quad = T_world_quad;
  q.width = width;
  q.height = height;
  q.texture = cv::Mat(1, 1, CV_8UC1, cv::Scalar(std::clamp(grey, 0.0, 255.0)));
  return q;
}

}  // namespace mrloc
