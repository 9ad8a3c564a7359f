#include "estimate/graph/measurement_set.h"

#include <algorithm>

#include "estimate/common/check.h"

namespace mrloc {

bool IsPointType(MeasurementType type) {
  return type == MeasurementType::kPosition || type == MeasurementType::kBearing ||
         type == MeasurementType::kDistance;
}

int MeasurementSet::LastStep() const {
  int K = 0;
  if (!inter_time.empty()) K = std::max(K, inter_time.back().k);
  if (!inter_robot.empty()) K = std::max(K, inter_robot.back().k);
  if (!landmark_rows.empty()) K = std::max(K, landmark_rows.back().k);
  return K;
}

std::vector<int> MeasurementSet::Robots() const {
  std::vector<int> robots;
  robots.reserve(initial.size());
  for (const auto& [robot, pose] : initial) robots.push_back(robot);
  return robots;
}

std::vector<StepRows> MeasurementSet::RowsByStep() const {
  const int K = LastStep();
  std::vector<StepRows> steps(K + 1);
  auto fill = [&](const auto& rows, auto member) {
    using Row = typename std::decay_t<decltype(rows)>::value_type;
    std::size_t b = 0;
    while (b < rows.size()) {
      std::size_t e = b;
      while (e < rows.size() && rows[e].k == rows[b].k) ++e;
      const int k = rows[b].k;
      MRLOC_CHECK(k >= 0 && k <= K, "step " << k << " outside [0, " << K << "]");
      MRLOC_CHECK(b == 0 || rows[b - 1].k < k, "rows not sorted by step");
      steps[k].*member = std::span<const Row>(rows.data() + b, e - b);
      b = e;
    }
  };
  fill(inter_time, &StepRows::inter_time);
  fill(inter_robot, &StepRows::inter_robot);
  fill(landmark_rows, &StepRows::landmark);
  return steps;
}

}  // namespace mrloc
