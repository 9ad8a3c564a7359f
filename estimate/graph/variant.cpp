#include "estimate/graph/variant.h"

#include "estimate/common/error.h"
#include "estimate/graph/project.h"

namespace mrloc {

MeasurementSet OnlyType(MeasurementSet set, MeasurementType type) {
  if (type != MeasurementType::kPose) set = ProjectMeasurementSet(set, type);
  std::erase_if(set.inter_robot, [&](const InterRobotRow& r) { return TypeOf(r.z) != type; });
  return set;
}

bool VariantUsesLandmarks(const std::string& variant) {
  return variant == "landmarks" || variant.ends_with("+landmarks");
}

std::string VariantBase(const std::string& variant) {
  constexpr std::string_view suffix = "+landmarks";
  return variant.ends_with(suffix) ? variant.substr(0, variant.size() - suffix.size()) : variant;
}

void CheckVariant(const std::string& variant, const std::string& command) {
  const std::string base = VariantBase(variant);
  if (base == "landmarks" || (base == "as-is" && command == "batch") || ParseMeasurementType(base)) return;
  throw UsageError(command + ": variant must be " + (command == "batch" ? "as-is, " : "") +
                   "pose, orientation, position, bearing or distance, optionally with +landmarks, or "
                   "landmarks, not '" + variant + "'");
}

MeasurementSet ApplyVariant(MeasurementSet set, const std::string& variant) {
  const bool landmarks = VariantUsesLandmarks(variant);
  const std::string base = VariantBase(variant);
  if (landmarks && set.landmarks.empty())
    throw InputError(set.source / "landmarks.csv", 0, "variant " + variant + " needs the landmark map (docs/formats.md §2)");
  if (!landmarks) set.landmark_rows.clear();
  if (base == "landmarks") {
    set.inter_robot.clear();
  } else if (base != "as-is") {
    const MeasurementType type = *ParseMeasurementType(base);
    set = OnlyType(std::move(set), type);
    // Landmark rows of the same type, so that a sighting recorded as several types (MR.CLAM:
    // distance, bearing and position) counts once; a landmark has no pose or orientation.
    if (IsPointType(type))
      std::erase_if(set.landmark_rows, [&](const LandmarkRow& r) { return TypeOf(r.z) != type; });
  }
  return set;
}

}  // namespace mrloc
