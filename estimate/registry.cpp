#include "estimate/registry.h"

#include <cctype>

#include <algorithm>

#include "estimate/common/error.h"
#include "estimate/estimators/cc_ekf.h"
#include "estimate/estimators/ci_ekf.h"
#include "estimate/estimators/depgo.h"
#include "estimate/estimators/dmap.h"
#include "estimate/estimators/dmap_approx.h"
#include "estimate/estimators/dr.h"
#include "estimate/estimators/ekf.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/drpgo_cov.h"
#include "estimate/estimators/epgo.h"
#include "estimate/estimators/iekf.h"
#include "estimate/estimators/mrpt.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/estimators/sci_ekf.h"

namespace mrloc {

const std::vector<EstimatorEntry>& Estimators() {
  // One line per estimator; the order is that of --help, --list and the tables.
  static const std::vector<EstimatorEntry> entries = {
      Entry<DeadReckoning>(),
      Entry<Drpgo>(),
      Entry<DrpgoCov>(),
      Entry<Depgo>(),
      Entry<Rpgo>(),
      Entry<Epgo>(),
      Entry<Iekf>(),
      Entry<Mrpt>(),
      Entry<Dmap>(),
      Entry<DmapApprox>(),
      Entry<Ekf>(),
      Entry<CiEkf>(),
      Entry<SciEkf>(),
      Entry<CcEkf>(),
  };
  return entries;
}

std::string_view BaseEstimatorName(std::string_view name) {
  const std::size_t at = name.find('@');
  if (at == std::string_view::npos) return name;
  const std::string_view label = name.substr(at + 1);
  if (label.empty()) return {};
  for (char c : label)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return {};
  return name.substr(0, at);
}

const EstimatorEntry* FindEstimator(std::string_view name) {
  const std::string_view base = BaseEstimatorName(name);
  for (const EstimatorEntry& e : Estimators())
    if (!base.empty() && e.name == base) return &e;
  return nullptr;
}

const EstimatorEntry& GetEstimator(std::string_view name) {
  if (const EstimatorEntry* e = FindEstimator(name)) return *e;
  std::string known;
  for (const EstimatorEntry& e : Estimators()) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw UsageError("unknown estimator '" + std::string(name) + "' (known: " + known + ")");
}

bool RunsOnVariant(std::string_view estimator, std::string_view variant) {
  return !GetEstimator(estimator).traits.pose_only || variant == "pose" || variant == "as-is";
}

std::vector<std::string> DefaultEstimators() {
  std::vector<std::string> names;
  for (const EstimatorEntry& e : Estimators())
    if (e.run_by_default) names.emplace_back(e.name);
  return names;
}

std::vector<std::string> InRegistryOrder(std::vector<std::string> names) {
  auto rank = [](const std::string& n) {
    const auto& all = Estimators();
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all[i].name == n) return i;
    return all.size();
  };
  std::stable_sort(names.begin(), names.end(), [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
  return names;
}

}  // namespace mrloc
