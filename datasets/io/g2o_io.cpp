#include "datasets/io/g2o_io.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>

#include <Eigen/Dense>

#include "datasets/io/csv.h"
#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/noise.h"

namespace mrloc {
namespace {

constexpr double kQuaternionTolerance = 1e-5;  // g2o prints 6 significant digits

// One line's whitespace-separated tokens, with FILE:LINE errors.
class Line {
 public:
  Line(const std::filesystem::path& file, long line, std::string_view text) : file_(file), line_(line) {
    std::size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
      std::size_t j = i;
      while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      if (j > i) tokens_.push_back(text.substr(i, j - i));
      i = j;
    }
  }
  bool empty() const { return tokens_.empty(); }
  std::string_view tag() const { return tokens_.front(); }
  // The line has the tag and exactly `n` numbers after it.
  void Expect(std::size_t n) const {
    if (tokens_.size() != n + 1)
      Fail(std::string(tag()) + " needs " + std::to_string(n) + " numbers, found " + std::to_string(tokens_.size() - 1));
  }
  long Id(std::size_t i) const {
    long v = 0;
    const std::string_view s = tokens_[i];
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size())
      Fail("vertex id '" + std::string(s) + "' is not a whole number");
    return v;
  }
  double Number(std::size_t i) const {
    double v = 0;
    const std::string_view s = tokens_[i];
    const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
      Fail("'" + std::string(s) + "' is not a finite number");
    return v;
  }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(file_, line_, what); }

 private:
  const std::filesystem::path& file_;
  long line_;
  std::vector<std::string_view> tokens_;
};

SO3 Quaternion(const Line& l, std::size_t i) {  // qx qy qz qw from token i
  const double qx = l.Number(i), qy = l.Number(i + 1), qz = l.Number(i + 2), qw = l.Number(i + 3);
  const double n = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  if (!(std::abs(n - 1) <= kQuaternionTolerance))
    l.Fail("quaternion norm " + FormatDouble(n) + " is not 1 (within 1e-5)");
  return SO3::FromQuaternion(qw, qx, qy, qz);
}

// The upper triangle of an n×n matrix from token i, row by row.
Covariance UpperTriangleAt(const Line& l, std::size_t i, int n) {
  std::vector<double> cells;
  for (int c = 0; c < TriangleCells(n); ++c) cells.push_back(l.Number(i + static_cast<std::size_t>(c)));
  return FromUpperTriangle(cells, n);
}

Mat6 CheckedInformation(const Line& l, const Mat6& info) {
  if (const std::string p = CovarianceProblem(info, 6); !p.empty()) l.Fail("information matrix: " + p);
  const Mat6 cov = info.inverse();
  if (const std::string p = CovarianceProblem(0.5 * (cov + cov.transpose()), 6); !p.empty())
    l.Fail("information matrix: its inverse: " + p);
  return info;
}

SE3 Planar(double x, double y, double theta) {
  return SE3(SO3::FromAxisAngle(Vec3::UnitZ(), theta), Vec3(x, y, 0));
}

}  // namespace

G2oGraph ReadG2o(const std::filesystem::path& file, const G2oReadOptions& options) {
  if (!(options.planar_sigma > 0) || !std::isfinite(options.planar_sigma))
    throw UsageError("planar_sigma must be a positive number");
  const std::string text = ReadFileToString(file);
  G2oGraph g;
  bool seen2 = false, seen3 = false;
  std::map<long, std::size_t> index;  // id → vertex
  std::size_t pos = 0;
  long line_no = 0;
  const auto set_dim = [&](const Line& l, int dim) {
    (dim == 2 ? seen2 : seen3) = true;
    if (seen2 && seen3) l.Fail("a file holds 2-D (SE2) or 3-D (SE3:QUAT) poses, not both");
    g.dim = dim;
  };
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    const Line l(file, line_no, std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    if (l.empty() || l.tag().front() == '#') continue;
    const std::string_view tag = l.tag();
    if (tag == "VERTEX_SE3:QUAT" || tag == "VERTEX_SE2") {
      const bool three = tag == "VERTEX_SE3:QUAT";
      set_dim(l, three ? 3 : 2);
      l.Expect(three ? 8 : 4);
      const long id = l.Id(1);
      const SE3 T = three ? SE3(Quaternion(l, 5), Vec3(l.Number(2), l.Number(3), l.Number(4)))
                          : Planar(l.Number(2), l.Number(3), l.Number(4));
      if (!index.emplace(id, g.vertices.size()).second) l.Fail("vertex " + std::to_string(id) + " is repeated");
      g.vertices.push_back({id, T, line_no});
    } else if (tag == "EDGE_SE3:QUAT" || tag == "EDGE_SE2") {
      const bool three = tag == "EDGE_SE3:QUAT";
      set_dim(l, three ? 3 : 2);
      l.Expect(three ? 2 + 7 + 21 : 2 + 3 + 6);
      G2oEdge e;
      e.from = l.Id(1);
      e.to = l.Id(2);
      e.line = line_no;
      for (const long id : {e.from, e.to})
        if (!index.count(id)) l.Fail("vertex " + std::to_string(id) + " is not defined above");
      if (e.from == e.to) l.Fail("an edge from vertex " + std::to_string(e.from) + " to itself");
      if (three) {
        e.T_from_to = SE3(Quaternion(l, 6), Vec3(l.Number(3), l.Number(4), l.Number(5)));
        e.information = CheckedInformation(l, UpperTriangleAt(l, 10, 6));
      } else {
        e.T_from_to = Planar(l.Number(3), l.Number(4), l.Number(5));
        const Covariance info2 = UpperTriangleAt(l, 6, 3);  // x y θ
        Mat6 info = Mat6::Zero();
        const int axis[3] = {0, 1, 5};                      // x, y, rz
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) info(axis[r], axis[c]) = info2(r, c);
        for (const int a : {2, 3, 4}) info(a, a) = 1 / (options.planar_sigma * options.planar_sigma);
        e.information = CheckedInformation(l, info);
      }
      g.edges.push_back(e);
    } else if (tag == "FIX") {
      l.Expect(1);
      if (!index.count(l.Id(1))) l.Fail("FIX " + std::to_string(l.Id(1)) + ": no such vertex above");
      g.fixed.push_back(l.Id(1));
    } else {
      ++g.other[std::string(tag)];
    }
  }
  if (g.vertices.empty()) throw InputError(file, 0, "no VERTEX_SE3:QUAT or VERTEX_SE2 line");
  return g;
}

G2oImport G2oToMeasurementSet(const G2oGraph& graph, const G2oImportOptions& options) {
  for (const double s : {options.anchor_sigma, options.free_sigma})
    if (!(s > 0) || !std::isfinite(s) || s * s < kMinCovarianceEigenvalue)
      throw UsageError("anchor_sigma and free_sigma must be positive numbers of at least 1e-12");
  MRLOC_CHECK(!graph.vertices.empty(), "a g2o graph without vertices");
  if (graph.vertices.size() >= static_cast<std::size_t>(INT_MAX)) throw InputError("too many vertices");
  G2oImport out;
  for (const auto& v : graph.vertices) out.ids.push_back(v.id);
  std::sort(out.ids.begin(), out.ids.end());
  const auto robot_of = [&](long id) {
    return static_cast<int>(std::lower_bound(out.ids.begin(), out.ids.end(), id) - out.ids.begin()) + 1;
  };
  out.anchors = graph.fixed.empty() ? std::vector<long>{graph.vertices.front().id} : graph.fixed;
  const std::set<long> anchored(out.anchors.begin(), out.anchors.end());
  for (const auto& v : graph.vertices) {
    const int r = robot_of(v.id);
    const double s = anchored.count(v.id) ? options.anchor_sigma : options.free_sigma;
    out.set.initial[r] = v.T_0v;
    out.set.initial_cov[r] = (s * s) * Mat6::Identity();
  }
  for (const auto& e : graph.edges) {
    InterRobotRow row;
    row.k = 0;
    row.observer = robot_of(e.from);
    row.target = robot_of(e.to);
    row.z = PoseMeasurement{e.T_from_to};
    const Mat6 cov = e.information.inverse();
    row.cov = 0.5 * (cov + cov.transpose());
    out.set.inter_robot.push_back(row);
  }
  return out;
}

G2oExport FormatG2o(const MeasurementSet& set) {
  G2oExport out;
  const std::vector<int> robots = set.Robots();
  const long r = static_cast<long>(robots.size());
  std::map<int, long> rank;
  for (long i = 0; i < r; ++i) rank[robots[static_cast<std::size_t>(i)]] = i;
  const auto id = [&](int robot, int k) { return static_cast<long>(k) * r + rank.at(robot); };
  const int K = set.LastStep();
  // Dead-reckoned values, the solvers' warm start.
  std::map<PoseId, SE3> value;
  for (const auto& [robot, T] : set.initial) value[{robot, 0}] = T;
  for (const auto& row : set.inter_time) value[{row.robot, row.k}] = value.at({row.robot, row.k - 1}) * row.T_prev_curr;
  std::ostringstream os, ids;
  ids << "id,k,robot\n";
  const auto pose = [&os](const SE3& T) {
    const Eigen::Quaterniond q = T.rotation().ToQuaternion();
    const Vec3& t = T.translation();
    for (const double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) os << ' ' << FormatDouble(v);
  };
  for (int k = 0; k <= K; ++k)
    for (const int robot : robots) {
      os << "VERTEX_SE3:QUAT " << id(robot, k);
      pose(value.at({robot, k}));
      os << '\n';
      ids << id(robot, k) << ',' << k << ',' << robot << '\n';
      ++out.vertices;
    }
  for (const int robot : robots) os << "FIX " << id(robot, 0) << '\n';
  const auto edge = [&](long from, long to, const SE3& T, const Covariance& cov) {
    os << "EDGE_SE3:QUAT " << from << ' ' << to;
    pose(T);
    const Covariance info = cov.size() == 0 ? Covariance(Mat6::Identity()) : Covariance(cov.inverse());
    for (const double v : UpperTriangle(0.5 * (info + info.transpose()))) os << ' ' << FormatDouble(v);
    os << '\n';
    ++out.edges;
  };
  // In step order, each step's odometry before its inter-robot rows, as G(k) grows.
  std::size_t t = 0, q = 0;
  for (int k = 0; k <= K; ++k) {
    for (; t < set.inter_time.size() && set.inter_time[t].k == k; ++t) {
      const auto& row = set.inter_time[t];
      edge(id(row.robot, k - 1), id(row.robot, k), row.T_prev_curr, row.cov);
    }
    for (; q < set.inter_robot.size() && set.inter_robot[q].k == k; ++q) {
      const auto& row = set.inter_robot[q];
      if (const auto* z = std::get_if<PoseMeasurement>(&row.z))
        edge(id(row.observer, k), id(row.target, k), z->T_ij, row.cov);
      else
        ++out.skipped["inter_robot " + std::string(ToString(TypeOf(row.z)))];
    }
  }
  for (const auto& row : set.landmark_rows) ++out.skipped["inter_landmark " + std::string(ToString(TypeOf(row.z)))];
  out.prior_covariance_dropped = !set.initial_cov.empty();
  out.text = os.str();
  out.ids_csv = ids.str();
  return out;
}

}  // namespace mrloc
