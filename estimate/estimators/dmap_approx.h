// `dmap-approx`: the approximate distributed MAP estimator of Nerurkar, Roumeliotis & Martinelli
// (2009), Sec. VI approach 3: dmap (dmap.h) with the DCG stopped after N iterations, N the team
// size, per LM iteration: O(KN²) operations per robot instead of O(K²N²). Everything else, the
// window, the marginalization and the messages, is dmap's.
#pragma once

#include "estimate/estimators/dmap.h"

namespace mrloc {

// dmap's options with cg_iterations = −1 (the team size) by default.
struct DmapApproxOptions : DmapOptions {
  DmapApproxOptions() { cg_iterations = -1; }
  void Validate() const { DmapOptions::Validate("dmap-approx"); }
};

class DmapApprox final : public RegisteredEstimator<DmapApprox> {
 public:
  static constexpr std::string_view kName = "dmap-approx";
  static constexpr std::string_view kDescription =
      "dmap with the distributed CG stopped after N iterations, N the team size (Nerurkar 2009, approach 3)";
  static constexpr EstimatorTraits kTraits = Dmap::kTraits;
  static constexpr bool kRunByDefault = false;
  using Options = DmapApproxOptions;

  explicit DmapApprox(DmapApproxOptions options = {});
  void Reset(const Priors& priors) override { impl_.Reset(priors); }
  StepOutput Step(const StepInput& in) override { return impl_.Step(in); }
  std::optional<PoseTable> Smoothed() const override { return impl_.Smoothed(); }

 private:
  Dmap impl_;
};

}  // namespace mrloc
