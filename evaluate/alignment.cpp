#include "evaluate/alignment.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Dense>

#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

struct Pair {
  PoseId id;
  const SE3* truth;
  const SE3* estimate;
};
std::vector<Pair> Matched(const PoseTable& truth, const PoseTable& estimates) {
  std::vector<Pair> pairs;
  for (const auto& [id, T] : estimates)
    if (const auto it = truth.find(id); it != truth.end()) pairs.push_back({id, &it->second, &T});
  return pairs;
}

Similarity Fit(const std::vector<const Pair*>& pairs, Alignment method) {
  MRLOC_CHECK(!pairs.empty(), "an alignment needs a pose");
  if (method == Alignment::kNone) return {};
  if (method == Alignment::kFirst) {
    const Pair& p = *pairs.front();
    Similarity S;
    S.R = p.truth->rotation().matrix() * p.estimate->rotation().matrix().transpose();
    S.t = p.truth->translation() - S.R * p.estimate->translation();
    return S;
  }
  std::vector<Vec3> x, y;
  for (const Pair* p : pairs) {
    x.push_back(p->estimate->translation());
    y.push_back(p->truth->translation());
  }
  return Umeyama(x, y, method == Alignment::kSim3);
}

}  // namespace

SE3 Similarity::Apply(const SE3& T) const {
  return SE3(SO3::FromMatrix(R * T.rotation().matrix()), s * (R * T.translation()) + t);
}

Similarity Umeyama(const std::vector<Vec3>& x, const std::vector<Vec3>& y, bool with_scale) {
  MRLOC_CHECK(x.size() == y.size(), "Umeyama needs paired points");
  if (x.size() < 3) throw InputError("alignment: " + std::to_string(x.size()) + " poses; se3 and sim3 need at least 3");
  const double n = static_cast<double>(x.size());
  Vec3 mx = Vec3::Zero(), my = Vec3::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  Mat3 Sxy = Mat3::Zero(), Sxx = Mat3::Zero();
  double var_x = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    Sxy += (y[i] - my) * (x[i] - mx).transpose() / n;  // eq. (38)
    Sxx += (x[i] - mx) * (x[i] - mx).transpose() / n;
    var_x += (x[i] - mx).squaredNorm() / n;            // eq. (36)
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> spread(Sxx);
  const Vec3 ev = spread.eigenvalues();  // ascending
  if (!(ev(1) > 1e-12 * ev(2)) || !(ev(2) > 0))
    throw InputError("alignment: the estimated positions are collinear; se3 and sim3 are undetermined (use first)");
  const Eigen::JacobiSVD<Mat3> svd(Sxy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 S = Mat3::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2, 2) = -1;  // eq. (39)–(43)
  Similarity out;
  out.R = svd.matrixU() * S * svd.matrixV().transpose();                            // eq. (40)
  out.s = with_scale ? (svd.singularValues().asDiagonal() * S).trace() / var_x : 1;  // eq. (42)
  out.t = my - out.s * out.R * mx;                                                  // eq. (41)
  return out;
}

std::vector<FittedAlignment> Align(const PoseTable& truth, const PoseTable& estimates, const AlignOptions& options,
                                   PoseTable* aligned) {
  if (options.steps < 0) throw UsageError("alignment: steps must be >= 0");
  const std::vector<Pair> pairs = Matched(truth, estimates);
  std::map<int, std::vector<const Pair*>> groups;  // robot (0: team) → the pairs it is fitted to
  for (const Pair& p : pairs)
    if (options.steps == 0 || p.id.k < options.steps)
      groups[options.scope == AlignScope::kTeam ? 0 : p.id.robot].push_back(&p);
  std::vector<FittedAlignment> fits;
  if (options.method == Alignment::kNone || groups.empty()) {
    if (options.method != Alignment::kNone) throw InputError("alignment: no estimate matches the truth in the steps fitted");
    fits.push_back({0, Similarity{}, 0});
    *aligned = estimates;
    return fits;
  }
  std::map<int, Similarity> by;
  for (const auto& [robot, g] : groups) {
    fits.push_back({robot, Fit(g, options.method), static_cast<long>(g.size())});
    by[robot] = fits.back().S;
  }
  aligned->clear();
  for (const auto& [id, T] : estimates) {
    const auto it = by.find(options.scope == AlignScope::kTeam ? 0 : id.robot);
    if (it == by.end()) throw InputError("alignment: robot " + std::to_string(id.robot) + " has no pose to fit to");
    aligned->emplace(id, it->second.Apply(T));
  }
  return fits;
}

std::vector<AteRow> Ate(const std::vector<PoseError>& errors) {
  std::map<int, AteRow> rows;
  std::map<int, double> sq, rot_sq;
  for (const PoseError& p : errors) {
    const double e = p.e_t.norm(), r = p.e_rot;
    for (const int robot : {0, p.id.robot}) {
      AteRow& a = rows[robot];
      a.robot = robot;
      ++a.n;
      a.mean += e;
      a.max = std::max(a.max, e);
      sq[robot] += e * e;
      rot_sq[robot] += r * r;
    }
  }
  std::vector<AteRow> out;
  for (auto& [robot, a] : rows) {
    const double n = static_cast<double>(a.n);
    a.mean /= n;
    a.rmse = std::sqrt(sq[robot] / n);
    a.rot_rmse = std::sqrt(rot_sq[robot] / n);
    out.push_back(a);
  }
  return out;
}

std::vector<RpeRow> Rpe(const PoseTable& truth, const PoseTable& estimates, const std::vector<double>& deltas) {
  for (const double d : deltas)
    if (!(d > 0) || !std::isfinite(d)) throw UsageError("RPE: every distance must be > 0");
  std::map<int, std::vector<Pair>> by_robot;  // in step order
  for (const Pair& p : Matched(truth, estimates)) by_robot[p.id.robot].push_back(p);
  std::vector<RpeRow> out;
  for (const auto& [robot, ps] : by_robot) {
    std::vector<double> length(ps.size(), 0);  // true path length from the first pose
    for (std::size_t i = 1; i < ps.size(); ++i)
      length[i] = length[i - 1] + (ps[i].truth->translation() - ps[i - 1].truth->translation()).norm();
    for (const double delta : deltas) {
      RpeRow row{robot, delta, 0, 0, 0, 0, 0};
      double t_sq = 0, r_sq = 0;
      for (std::size_t i = 0; i < ps.size(); ++i) {
        const auto j = static_cast<std::size_t>(
            std::lower_bound(length.begin() + static_cast<long>(i), length.end(), length[i] + delta) - length.begin());
        if (j >= ps.size()) break;  // lengths only grow: no later i has a pair either
        const SE3 E = (ps[i].truth->Inverse() * *ps[j].truth).Inverse() * (ps[i].estimate->Inverse() * *ps[j].estimate);
        const double et = E.translation().norm();
        const double er = SO3::Distance(E.rotation(), SO3());
        ++row.n;
        row.trans_mean += et;
        row.rot_mean += er;
        t_sq += et * et;
        r_sq += er * er;
      }
      if (row.n == 0) continue;
      const double n = static_cast<double>(row.n);
      row.trans_mean /= n;
      row.rot_mean /= n;
      row.trans_rmse = std::sqrt(t_sq / n);
      row.rot_rmse = std::sqrt(r_sq / n);
      out.push_back(row);
    }
  }
  return out;
}

}  // namespace mrloc
