// `depgo`: D-EPGO, the distributed baseline of Knuth & Barooah Sec. 6.3: "we provide the same
// local measurement graph to both the D-RPGO algorithm as well as a EPGO algorithm, which we call
// the D-EPGO algorithm." Every step, agent and message is drpgo's (drpgo.h: priors, the one
// exchange each way per pair of neighbours, landmarks, the channel's counts); only the solve of
// each G_i(k) differs: EPGO's quaternion cost (epgo_cost.h) by Levenberg–Marquardt
// (epgo_levenberg_marquardt.h) instead of Algorithm 1, robust losses included.
#pragma once

#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/epgo.h"
#include "estimate/solvers/epgo_levenberg_marquardt.h"

namespace mrloc {

// epgo's shared options (epgo.h): the solver, the landmark gate, the weighting, the known prior, and the
// χ² gate, PCM and robust loss as drpgo's (at the priors, per pair, inside every local solve).
struct DepgoOptions : EpgoSharedOptions {
  void Validate() const { EpgoSharedOptions::Validate("depgo"); }
  // drpgo's options with these values (its Algorithm 1 fields unused).
  DrpgoOptions Local() const;
};

class Depgo final : public RegisteredEstimator<Depgo> {
 public:
  static constexpr std::string_view kName = "depgo";
  static constexpr std::string_view kDescription =
      "distributed EPGO: drpgo's local graphs G_i(k) and messages, solved by EPGO (Sec. 6.3)";
  static constexpr EstimatorTraits kTraits{.uses_landmarks = true, .distributed = true};
  static constexpr bool kRunByDefault = false;
  using Options = DepgoOptions;

  explicit Depgo(DepgoOptions options = {});
  void Reset(const Priors& priors) override { impl_.Reset(priors); }
  StepOutput Step(const StepInput& in) override { return impl_.Step(in); }

 private:
  Drpgo impl_;
};

}  // namespace mrloc
