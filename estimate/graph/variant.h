// Variants of a measurement set, as batch and process run them (docs/formats.md §6): the rows
// of one measurement type, with or without the landmark sightings. A variant name is
//   as-is                 the set as given (batch only)
//   TYPE                  pose, orientation, position, bearing or distance
//   TYPE+landmarks        with the landmark sightings of that type (as-is+landmarks: all of them)
//   landmarks             every landmark sighting and no inter-robot row
#pragma once

#include <string>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

// The inter-robot rows of one type: pose rows projected to it (Knuth & Barooah Sec. 6), rows of
// other types dropped. `mrloc project` keeps other rows instead (project.h).
MeasurementSet OnlyType(MeasurementSet set, MeasurementType type);

bool VariantUsesLandmarks(const std::string& variant);
// The variant without its "+landmarks" suffix.
std::string VariantBase(const std::string& variant);
// UsageError for an unknown variant; `command` is "batch" or "process" (only batch has as-is).
void CheckVariant(const std::string& variant, const std::string& command);
// The set a variant runs on: TYPE keeps the inter-robot rows of TYPE (pose rows projected) and no
// landmark rows; TYPE+landmarks adds the landmark rows of TYPE (all of them for pose and
// orientation, which a point cannot give); landmarks keeps every landmark row and no inter-robot
// row. A landmark variant of a set without landmarks.csv is an InputError.
MeasurementSet ApplyVariant(MeasurementSet set, const std::string& variant);

}  // namespace mrloc
