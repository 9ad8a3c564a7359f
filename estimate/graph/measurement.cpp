#include "estimate/graph/measurement.h"

#include "estimate/common/check.h"

namespace mrloc {

std::string_view ToString(MeasurementType type) {
  switch (type) {
    case MeasurementType::kPose: return "pose";
    case MeasurementType::kOrientation: return "orientation";
    case MeasurementType::kPosition: return "position";
    case MeasurementType::kBearing: return "bearing";
    case MeasurementType::kDistance: return "distance";
  }
  MRLOC_CHECK(false, "bad MeasurementType " << static_cast<int>(type));
}

std::optional<MeasurementType> ParseMeasurementType(std::string_view name) {
  for (MeasurementType t : kAllMeasurementTypes) {
    if (ToString(t) == name) return t;
  }
  return std::nullopt;
}

std::optional<Measurement> ProjectPose(const PoseMeasurement& z, MeasurementType to) {
  const Vec3& t = z.T_ij.translation();
  switch (to) {
    case MeasurementType::kPose: return Measurement{z};
    case MeasurementType::kOrientation: return Measurement{OrientationMeasurement{z.T_ij.rotation()}};
    case MeasurementType::kPosition: return Measurement{PositionMeasurement{t}};
    case MeasurementType::kBearing: {
      const double n = t.norm();
      if (!(n > 0)) return std::nullopt;
      return Measurement{BearingMeasurement{t / n}};
    }
    case MeasurementType::kDistance: return Measurement{DistanceMeasurement{t.norm()}};
  }
  MRLOC_CHECK(false, "bad MeasurementType " << static_cast<int>(to));
}

Measurement Predict(MeasurementType type, const SE3& T_0i, const SE3& T_0j) {
  const PoseMeasurement pose{T_0i.Inverse() * T_0j};
  auto z = ProjectPose(pose, type);
  MRLOC_CHECK(z.has_value(), "bearing between coincident positions");
  return *z;
}

}  // namespace mrloc
