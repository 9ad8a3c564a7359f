// `cc-ekf`: a decentralized EKF that keeps the robots' cross-covariances as pairwise factors
// (Luft, Schubert, Roumeliotis and Burgard, "Recursive decentralized localization for multi-robot
// systems with asynchronous pairwise communication", IJRR 37(10), 2018; mrloc's option, beyond
// the two papers; docs/estimators.md, "cc-ekf").
//
// Each robot i keeps its pose T̂_0i, its covariance P_i (of ξ in T̂·Exp(ξ)) and, for every other
// robot j, a factor σ_ij with Cov(ξ_i, ξ_j) = σ_ij σ_jiᵀ; σ_ij = 0 at the start (independent
// priors). Nobody holds the joint covariance:
// 1. prediction: T̂ ← T̂Û, P ← F P Fᵀ + Q and σ_ij ← F σ_ij for every j, F = Ad(Û⁻¹) (noise.h):
//    the cross-covariance propagates as F_i Σ_ij F_jᵀ, each robot applying its own F;
// 2. own landmark sightings: the EKF update of joint_filter.h, then σ_ij ← P_i⁺ P_i⁻¹ σ_ij, which
//    is Σ_ij's exact update (I − KH)Σ_ij for the optimal gain;
// 3. each pair (a, b), a < b, with rows between them at k, in order: a sends b its pose, P_a,
//    σ_ab and its rows about b; b forms the joint prior [P_a, σ_ab σ_baᵀ; ·, P_b], makes the joint
//    EKF update of joint_filter.h with every row of the pair (those that pass the χ² gate, when
//    chi2_gate is set), and replies with a's pose, P_a⁺ and Σ_ab⁺. Then σ_ab ← Σ_ab⁺ and
//    σ_ba ← I: the pair's joint covariance is exact;
// 4. a robot l outside the pair is not told. Its cross-covariance with a and b is approximated by
//    σ_al ← P_a⁺ P_a⁻¹ σ_al and σ_bl ← P_b⁺ P_b⁻¹ σ_bl (Luft et al.'s approximation): exact if l were
//    uncorrelated with the other robot of the pair, not a bound otherwise. The consistency is
//    measured (docs/estimators.md), not proved.
//    The approximated factors can even make a pair's joint prior indefinite (measured on MR.CLAM);
//    the cross block is then scaled down until it is admissible (AdmissibleCrossCovariance).
// With 2 robots nothing is approximated: it is the centralized ekf, step for step.
//
// Messages: 6 + 21 + 36 numbers (pose, covariance, factor) and the sender's rows each way: two
// per measuring pair and step, O(N_i) per robot per step. Every row needs a covariance.
#pragma once

#include <map>
#include <vector>

#include "estimate/distributed/channel.h"
#include "estimate/estimator.h"
#include "estimate/estimators/joint_filter.h"

namespace mrloc {

struct CcEkfOptions {
  // rad; > 0: leave out landmark sightings further than this from the prediction's direction
  // (graph/gate.h); 0: use every sighting
  double landmark_gate = 0;
  // m and rad per axis: the initial covariance of a robot whose initial pose has none (known)
  double known_prior_sigma = CostOptions{}.known_prior_sigma;
  // χ² innovation gate quantile p in (0, 1); 0: off. Robot b leaves out of the pair's update each
  // row whose innovation at the joint prior has rᵀ(HPHᵀ + I)⁻¹r > χ²_d(p), as the ekf's gate
  double chi2_gate = 0;

  // Throws UsageError naming the first bad field.
  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("landmark_gate", landmark_gate);
    v("known_prior_sigma", known_prior_sigma);
    v("chi2_gate", chi2_gate);
  }
};

// One leg of a pair's exchange at step k: the sender's pose, covariance and cross factor with
// the recipient (request), or the sender's new pose, covariance and joint cross-covariance
// returned to the requester (reply: `measurements` empty).
struct CcEkfMessage {
  int from = 0;
  int to = 0;
  int k = 0;
  SE3 T;
  Mat6 P = Mat6::Zero();
  Mat6 sigma = Mat6::Zero();
  std::vector<InterRobotRow> measurements;
};
long NumbersIn(const CcEkfMessage& m);

// The largest canonical correlation a pair's joint prior may have: ‖P_a^-½ C P_b^-½‖₂ (Cholesky
// factors) below 1 keeps [P_a C; Cᵀ P_b] positive definite.
inline constexpr double kMaxCrossCorrelation = 0.999;
// C, or C scaled down along its ray until the joint prior [P_a C; Cᵀ P_b] has no canonical
// correlation above kMaxCrossCorrelation. P_a and P_b must be positive definite (CHECKed).
Mat6 AdmissibleCrossCovariance(const Mat6& P_a, const Mat6& P_b, const Mat6& C);

class CcEkf final : public RegisteredEstimator<CcEkf> {
 public:
  static constexpr std::string_view kName = "cc-ekf";
  static constexpr std::string_view kDescription =
      "decentralized EKF: own pose, covariance and cross-covariance factors, exact pairwise updates (Luft 2018)";
  static constexpr EstimatorTraits kTraits{.uses_landmarks = true, .distributed = true, .gives_covariance = true};
  static constexpr bool kRunByDefault = false;
  using Options = CcEkfOptions;

  explicit CcEkf(CcEkfOptions options = {});
  void Reset(const Priors& priors) override;
  StepOutput Step(const StepInput& in) override;

 private:
  struct Agent {
    SE3 T;
    Mat6 P = Mat6::Zero();
    std::map<int, Mat6> sigma;  // other robot j → σ_ij
  };
  // σ_il ← P⁺ P⁻¹ σ_il for every l but `except` (0: none), after an update from P to P⁺.
  static void CarryFactors(Agent* a, const Mat6& P_before, int except);
  // Step 3 for the pair (a, b) with a's rows about b, `ab`, and b's about a, `ba`; the rows the
  // χ² gate leaves out are appended to *rejected.
  void ExchangeAndUpdate(int a, int b, const std::vector<InterRobotRow>& ab, const std::vector<InterRobotRow>& ba,
                         int k, std::vector<RejectedRow>* rejected);

  CcEkfOptions options_;
  std::map<int, Agent> agent_;  // robot → its private state
  SimulatedChannel<CcEkfMessage> channel_;
  int next_k_ = 0;
};

}  // namespace mrloc
