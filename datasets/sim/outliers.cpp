#include "datasets/sim/outliers.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "datasets/sim/draw.h"
#include "estimate/common/check.h"

namespace mrloc {

namespace {

SO3 UniformRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  // Haar: a normalized 4-D Gaussian. Drawn last coefficient first (Draw3's order).
  const double z = n(rng), y = n(rng), x = n(rng), w = n(rng);
  Eigen::Quaterniond q(w, x, y, z);
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  q.normalize();
  return SO3::FromQuaternion(q);
}

Vec3 UniformInCube(double half, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-half, half);
  return Draw3(u, rng);
}

Vec3 UniformOnSphere(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  const Vec3 v = Draw3(n, rng);
  return v.norm() < 1e-12 ? Vec3::UnitX() : Vec3(v.normalized());
}

Measurement UniformValue(MeasurementType type, double range, std::mt19937_64& rng) {
  switch (type) {
    case MeasurementType::kPose: {
      const SO3 R = UniformRotation(rng);
      return PoseMeasurement{SE3(R, UniformInCube(range, rng))};
    }
    case MeasurementType::kOrientation: return OrientationMeasurement{UniformRotation(rng)};
    case MeasurementType::kPosition: return PositionMeasurement{UniformInCube(range, rng)};
    case MeasurementType::kBearing: return BearingMeasurement{UniformOnSphere(rng)};
    case MeasurementType::kDistance: break;
  }
  return DistanceMeasurement{std::uniform_real_distribution<double>(0, range)(rng)};
}

Measurement Flipped(const Measurement& z) {
  if (const auto* p = std::get_if<PoseMeasurement>(&z)) return PoseMeasurement{FlipPose(p->T_ij)};
  if (const auto* o = std::get_if<OrientationMeasurement>(&z)) {
    // Without a translation the line of sight is unknown: the observer's own x axis (its camera).
    return OrientationMeasurement{FlipPose(SE3(o->R_ij, Vec3::UnitX())).rotation()};
  }
  if (const auto* p = std::get_if<PositionMeasurement>(&z)) return PositionMeasurement{-p->t_ij};
  if (const auto* b = std::get_if<BearingMeasurement>(&z)) return BearingMeasurement{-b->tau_ij};
  MRLOC_CHECK(false, "a distance cannot flip");
  return z;
}

}  // namespace

SE3 FlipPose(const SE3& T_ij) {
  const Vec3 t = T_ij.translation();
  const Vec3 to_observer = t.norm() > 1e-12 ? Vec3(-t.normalized()) : Vec3(-Vec3::UnitX());
  const Mat3 R = T_ij.rotation().matrix();
  Vec3 n = R.col(0);
  for (int a = 0; a < 3; ++a)
    for (double sign : {1.0, -1.0})
      if (sign * R.col(a).dot(to_observer) > n.dot(to_observer)) n = sign * R.col(a);
  const double theta = std::max(std::acos(std::clamp(n.dot(to_observer), -1.0, 1.0)), std::numbers::pi / 12);
  Vec3 axis = n.cross(to_observer);
  if (axis.norm() < 1e-9) {  // seen head-on: any axis across the line of sight
    axis = to_observer.cross(std::abs(to_observer.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY());
  }
  axis.normalize();
  return SE3(SO3::Exp(Vec3(2 * theta * axis)) * T_ij.rotation(), t);
}

std::vector<OutlierRow> InjectOutliers(const OutlierOptions& o, int robots, std::uint64_t seed, MeasurementSet* set) {
  std::vector<OutlierRow> out;
  const std::size_t n = set->inter_robot.size();
  const auto count = static_cast<std::size_t>(std::llround(o.fraction * static_cast<double>(n)));
  if (count == 0) return out;
  std::mt19937_64 rng(seed);
  // The first `count` entries of a partial Fisher–Yates shuffle: a uniform subset.
  std::vector<std::size_t> index(n);
  for (std::size_t i = 0; i < n; ++i) index[i] = i;
  for (std::size_t i = 0; i < count; ++i) {
    std::uniform_int_distribution<std::size_t> pick(i, n - 1);
    std::swap(index[i], index[pick(rng)]);
  }
  index.resize(count);
  std::sort(index.begin(), index.end());
  for (std::size_t i : index) {
    InterRobotRow& row = set->inter_robot[i];
    MRLOC_CHECK(row.source_line > 0, "inter-robot row " << i << " has no line");
    const MeasurementType type = TypeOf(row.z);
    std::vector<OutlierKind> kinds;
    if (robots >= 3) kinds.push_back(OutlierKind::kWrongRobot);
    if (type != MeasurementType::kDistance) kinds.push_back(OutlierKind::kFlip);
    kinds.push_back(OutlierKind::kUniform);
    OutlierKind kind = o.kind;
    if (kind == OutlierKind::kMixed) {
      kind = kinds[std::uniform_int_distribution<std::size_t>(0, kinds.size() - 1)(rng)];
    } else if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
      MRLOC_CHECK(kind == OutlierKind::kFlip, "wrong_robot needs 3 robots (SimOptions::Validate)");
      kind = OutlierKind::kUniform;  // a distance cannot flip
    }
    switch (kind) {
      case OutlierKind::kWrongRobot: {
        // Another robot than the observer and the true target, uniformly.
        int j = std::uniform_int_distribution<int>(1, robots - 2)(rng);
        for (int skip : {std::min(row.observer, row.target), std::max(row.observer, row.target)})
          if (j >= skip) ++j;
        row.target = j;
        break;
      }
      case OutlierKind::kFlip: row.z = Flipped(row.z); break;
      case OutlierKind::kUniform: row.z = UniformValue(type, o.range, rng); break;
      case OutlierKind::kMixed: MRLOC_CHECK(false, "mixed is resolved above");
    }
    out.push_back({row.source_line, row.k, row.observer, row.target, TypeOf(row.z), kind});
  }
  return out;
}

}  // namespace mrloc
