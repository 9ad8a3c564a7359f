// Inter-robot and inter-time measurements as plain data (Knuth & Barooah Sec. 2, eq. (1)).
// Robot i observes robot j; every quantity is expressed in the observer's frame i.
#pragma once

#include <span>
#include <optional>
#include <string_view>
#include <variant>

#include "estimate/lie/se3.h"

namespace mrloc {

enum class MeasurementType { kPose, kOrientation, kPosition, kBearing, kDistance };

inline constexpr MeasurementType kAllMeasurementTypes[] = {
    MeasurementType::kPose, MeasurementType::kOrientation, MeasurementType::kPosition,
    MeasurementType::kBearing, MeasurementType::kDistance};

// "pose", "orientation", "position", "bearing", "distance" (docs/formats.md §2).
std::string_view ToString(MeasurementType type);
// The names, in enum order, for options fields (estimate/common/fields.h).
inline constexpr std::string_view kMeasurementTypeNames[] = {"pose", "orientation", "position", "bearing", "distance"};
inline std::span<const std::string_view> EnumNames(MeasurementType) { return kMeasurementTypeNames; }
std::optional<MeasurementType> ParseMeasurementType(std::string_view name);

// T_ij: maps points in frame j into frame i.
struct PoseMeasurement {
  SE3 T_ij;
};
// R_ij = R_iᵀR_j: rotates vectors in frame j into frame i.
struct OrientationMeasurement {
  SO3 R_ij;
};
// t_ij = R_iᵀ(t_j − t_i): position of j in frame i.
struct PositionMeasurement {
  Vec3 t_ij;
};
// τ_ij = t_ij / ‖t_ij‖: unit direction to j in frame i.
struct BearingMeasurement {
  Vec3 tau_ij;
};
// δ_ij = ‖t_j − t_i‖.
struct DistanceMeasurement {
  double d_ij = 0;
};

// The alternative index equals the MeasurementType value.
using Measurement = std::variant<PoseMeasurement, OrientationMeasurement, PositionMeasurement,
                                 BearingMeasurement, DistanceMeasurement>;

inline MeasurementType TypeOf(const Measurement& z) {
  return static_cast<MeasurementType>(z.index());
}

// The noise-free measurement of `type` that robot i at T_0i makes of robot j at T_0j (eq. (1)).
// A bearing between coincident positions is undefined: CHECK-fails (callers test first).
Measurement Predict(MeasurementType type, const SE3& T_0i, const SE3& T_0j);

// The `to` part of a pose measurement (docs/formats.md §2 table). Returns nullopt for a bearing of
// a zero translation, which has no direction.
std::optional<Measurement> ProjectPose(const PoseMeasurement& z, MeasurementType to);

}  // namespace mrloc
