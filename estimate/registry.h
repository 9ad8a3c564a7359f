// The estimator registry: every estimator mrloc can run, each registered once (registry.cpp)
// with its name, a one-line description, its options type and its traits. Nothing else in the
// program names an estimator: the CLI, configs, process, batch, reproduce and the plots look
// estimators up here and decide from their traits (docs/architecture.md, "Adding an estimator").
//
// An estimator class E registers with one line, `Entry<E>()`, and declares beside itself
//   static constexpr std::string_view kName, kDescription;
//   static constexpr EstimatorTraits kTraits;
//   static constexpr bool kRunByDefault;  // in the default list of process, batch and studies
//   using Options = ...;                  // in-class defaults, Validate(), VisitFields()
//   explicit E(Options);
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "estimate/common/fields.h"
#include "estimate/estimator.h"

namespace mrloc {

// One estimator's options, type-erased: walk the fields, validate, build the estimator.
class EstimatorOptions {
 public:
  virtual ~EstimatorOptions() = default;
  virtual void VisitFields(FieldVisitor& v) = 0;
  // Throws UsageError naming the first bad field.
  virtual void Validate() const = 0;
  virtual std::unique_ptr<Estimator> Make() const = 0;
  // The options struct's bytes, for the test that its fields cover it (test_config.cpp).
  virtual std::pair<const void*, std::size_t> Storage() const = 0;
};

struct EstimatorEntry {
  std::string_view name;
  std::string_view description;
  EstimatorTraits traits;
  bool run_by_default = false;
  // The options at their defaults.
  std::function<std::unique_ptr<EstimatorOptions>()> default_options;
};

// Every registered estimator, in the order of registry.cpp (the order of lists and tables).
const std::vector<EstimatorEntry>& Estimators();
// A labelled configuration "NAME@LABEL" (rpgo@gnc) is estimator NAME with the options of
// section NAME and then of section NAME@LABEL of the config (pipeline/config.h), run and written
// under the whole name, so that a study can compare one estimator's options side by side. LABEL
// is letters, digits, '_' and '-'. The estimator's name: the part before '@'; "" if the label is
// malformed.
std::string_view BaseEstimatorName(std::string_view name);
// nullptr for an unknown name (of a labelled configuration: an unknown base or a bad label).
const EstimatorEntry* FindEstimator(std::string_view name);
// UsageError "unknown estimator 'x' (known: ...)" for an unknown name.
const EstimatorEntry& GetEstimator(std::string_view name);
// The names of the estimators with run_by_default, in registry order.
std::vector<std::string> DefaultEstimators();
// Whether process and batch run `estimator` on `variant` (variant.h names): a pose-only
// estimator runs on "pose" and "as-is" only; every other on every variant.
bool RunsOnVariant(std::string_view estimator, std::string_view variant);
// Names in registry order (unknown names last, in the given order).
std::vector<std::string> InRegistryOrder(std::vector<std::string> names);

namespace registry_detail {
template <typename E>
class OptionsOf final : public EstimatorOptions {
 public:
  void VisitFields(FieldVisitor& v) override { options_.VisitFields(v); }
  void Validate() const override { options_.Validate(); }
  std::unique_ptr<Estimator> Make() const override { return std::make_unique<E>(options_); }
  std::pair<const void*, std::size_t> Storage() const override { return {&options_, sizeof options_}; }

 private:
  typename E::Options options_;
};
}  // namespace registry_detail

// The registration of estimator E (see the top of this file).
template <typename E>
EstimatorEntry Entry() {
  return {E::kName, E::kDescription, E::kTraits, E::kRunByDefault,
          [] { return std::make_unique<registry_detail::OptionsOf<E>>(); }};
}

}  // namespace mrloc
