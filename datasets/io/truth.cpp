#include "datasets/io/truth.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"

namespace mrloc {

TruthSamples ReadTruthSamples(const std::filesystem::path& file, long* duplicates) {
  std::string header;
  {
    std::ifstream in(file);
    std::getline(in, header);
  }
  const bool planar = header.rfind("t,robot,x,y,heading", 0) == 0;
  CsvReader r(file, planar ? std::vector<std::string_view>{"t", "robot", "x", "y", "heading"}
                           : std::vector<std::string_view>{"t", "robot", "x", "y", "z", "qw", "qx", "qy", "qz"});
  TruthSamples samples;
  *duplicates = 0;
  while (r.Next()) {
    TruthSample s;
    s.t = r.Double(0);
    const int robot = r.Int(1);
    s.T_world_body = planar ? SE3(SO3::FromAxisAngle(Vec3::UnitZ(), r.Double(4)), Vec3(r.Double(2), r.Double(3), 0.0))
                            : ReadPoseCells(r, 2);
    auto& v = samples[robot];
    if (!v.empty() && s.t < v.back().t)
      throw InputError(file, r.line(), "time goes backwards for robot " + std::to_string(robot));
    if (!v.empty() && s.t == v.back().t) {
      ++*duplicates;
      continue;
    }
    v.push_back(s);
  }
  return samples;
}

SE3 InterpolatePose(const SE3& a, const SE3& b, double f) {
  const Vec3 w = (a.rotation().Inverse() * b.rotation()).Log();
  return SE3(a.rotation() * SO3::Exp(f * w), (1 - f) * a.translation() + f * b.translation());
}

std::optional<SE3> TruthAt(const std::vector<TruthSample>& v, double t, double max_span) {
  auto hi = std::lower_bound(v.begin(), v.end(), t, [](const TruthSample& s, double x) { return s.t < x; });
  if (hi != v.end() && std::abs(hi->t - t) <= 1e-9) return hi->T_world_body;
  if (hi == v.end() || hi == v.begin()) return std::nullopt;
  const auto lo = hi - 1;
  if (hi->t - lo->t > max_span) return std::nullopt;
  return InterpolatePose(lo->T_world_body, hi->T_world_body, (t - lo->t) / (hi->t - lo->t));
}

}  // namespace mrloc
