// `dmap`: the distributed MAP estimator of Nerurkar, Roumeliotis & Martinelli (ICRA 2009), on
// mrloc's 3-D measurement sets (docs/estimators.md, "dmap").
//
// The window (Sec. III): the poses of every robot at steps k0..k. Its cost is eq. (4) in mrloc's
// weighted form (graph.h, Weighting::kCovariance): ½ Σ ‖W r‖² over the inter-time rows (the
// motion terms), the inter-robot rows of any type and landmark sightings, plus the prior: the
// initial.csv pose edges while k0 = 0, afterwards the marginal prior of Sec. V-C,
//   f0 − c_modᵀ r + ½ rᵀ D_mod r,  r = x_k0 ⊟ x̂_k0,margin = [t − t̂; Log(R̂ᵀR)] per robot,
// whose first-estimate D_mod, c_mod and linearization point x̂_margin stay fixed.
//
// Solve (Sec. IV, Alg. 1, as mrloc reads it): χ² is the cost (Σ of squared whitened residuals,
// not the printed (Aᵀb)ᵀAᵀb, which is the squared gradient); λ starts at 10⁻³ (initial_lambda),
// (H + λI)δx = e is solved by the distributed conjugate gradient (distributed/dcg.h), a step
// that does not lower χ² multiplies λ by 10 and is retried, an accepted one divides it by 10, and
// the solve stops after an accepted step that lowered χ² by less than 1 % (relative_decrease) —
// the printed "Ensure" line read as that stopping test, since the printed loop has none.
//
// Data (Sec. V-A): robot i holds the rows of H and e of its own poses and builds them from its
// own measurements, the measurements of it that observers send it, and the estimates the team
// shares (after each DCG every robot holds the whole δx, so every estimate). Messages per step:
// an observer sends each measurement with its covariance (upper triangle) to its target, and
// each robot with an inter-robot row at k broadcasts its new pose (6 numbers). Per LM iteration:
// the DCG's messages, and two tree sums of χ² (before and after the step) broadcast by the root.
//
// Marginalization (Sec. V-C, Alg. 2): once the window holds `window` steps, after its solve, the
// oldest `marginalize_every` steps are marginalized, one step at a time (the same Schur
// complement as all at once, at the same linearization point; Table II's l = 1): the terms that
// touch step k0 are linearized, [A B c_m] is reduced by the distributed Gauss–Jordan
// (distributed/gauss_jordan.h), and robot i forms its rows of D_mod = D_1m − BᵀA⁻¹B and
// c_mod = c_1m − BᵀA⁻¹c_m (B couples a robot's k0 pose only to its own k0+1 pose, so this is
// local), with f0 = f_old − ½ c_mᵀA⁻¹c_m. What that costs in consistency: the marginalized terms
// keep the Jacobians of x̂_margin while the window's terms are relinearized, so the prior's
// information is that of a stale linearization point, and the directions it asserts are not those
// the current terms would (the first-estimate inconsistency of Huang, Mourikis & Roumeliotis,
// 2008); the error grows with the distance between x̂_margin and the current estimate.
//
// Estimates: at a solve step, the window's solution at step k; otherwise dead reckoning from the
// window's newest values. Smoothed(): the marginalized poses as they were at marginalization and
// the final window.
#pragma once

#include <deque>
#include <map>
#include <vector>

#include "estimate/distributed/channel.h"
#include "estimate/distributed/dcg.h"
#include "estimate/distributed/team.h"
#include "estimate/estimator.h"
#include "estimate/graph/graph.h"

namespace mrloc {

struct DmapOptions {
  // K: the most steps the window holds; 0: every step (no marginalization, the full batch)
  int window = 10;
  // solve at every step k with (k + 1) mod solve_every = 0, and whenever the window is full
  int solve_every = 5;
  // once the window holds `window` steps, marginalize this many of the oldest (1..window−1)
  int marginalize_every = 5;
  // DCG iterations per LM iteration: 0: to convergence (dmap); −1: the team size N (approach 3
  // of Sec. VI, dmap-approx); > 0: at most this many
  int cg_iterations = 0;
  double cg_tolerance = 1e-12;        // the DCG stops when ‖g‖ ≤ this·‖e‖
  // none: the paper's CG; block_jacobi: each robot preconditions with its own 6×6 diagonal blocks
  // (no messages; the same converged solution in fewer iterations, distributed/dcg.h)
  DcgPreconditioner cg_preconditioner = DcgPreconditioner::kNone;
  double initial_lambda = 1e-3;       // Alg. 1 line 2: λ, multiplying I
  double relative_decrease = 0.01;    // Alg. 1: stop after an accepted step lowering χ² by less than this fraction
  int max_iterations = 100;           // LM iterations (accepted or not) per solve
  // m and rad per axis: the prior of a robot whose initial pose has no covariance (known)
  double known_prior_sigma = CostOptions{}.known_prior_sigma;
  // rad; > 0: leave out landmark sightings further than this from the direction predicted by the
  // robot's dead-reckoned new pose (graph/gate.h); 0: use every sighting
  double landmark_gate = 0;

  // Throws UsageError naming the first bad field; `who` names the estimator.
  void Validate(const char* who = "dmap") const;
  void VisitFields(FieldVisitor& v) {
    v("window", window);
    v("solve_every", solve_every);
    v("marginalize_every", marginalize_every);
    v("cg_iterations", cg_iterations);
    v("cg_tolerance", cg_tolerance);
    v("cg_preconditioner", cg_preconditioner);
    v("initial_lambda", initial_lambda);
    v("relative_decrease", relative_decrease);
    v("max_iterations", max_iterations);
    v("known_prior_sigma", known_prior_sigma);
    v("landmark_gate", landmark_gate);
  }
};

// The data message of Sec. V-A: an observer's measurements of the target at step k with their
// covariances (upper triangles), or (no measurements) a robot's new pose estimate, 6 numbers.
struct DmapDataMessage {
  int from = 0;
  int to = 0;
  std::vector<InterRobotRow> measurements;
  std::optional<SE3> pose;
};
long NumbersIn(const DmapDataMessage& m);

// The team's sliding-window MAP problem (the paper's H, e and marginal prior, distributed).
class DmapWindow {
 public:
  DmapWindow(const DmapOptions& options, const Priors& priors);

  // Adds step k (k = last_step() + 1): new poses by dead reckoning, the rows, the data messages.
  // Returns how many landmark sightings the gate left out.
  long AddStep(const StepInput& in);
  // Alg. 1 over the window by the DCG.
  SolveSummary Solve();
  // Marginalizes the oldest `steps` steps (fewer than the window holds), one at a time.
  void Marginalize(int steps);

  int first_step() const { return first_; }
  int last_step() const { return first_ + static_cast<int>(x_.size()) - 1; }
  int steps() const { return static_cast<int>(x_.size()); }
  const SE3& Pose(int robot, int k) const;
  void SetPose(int robot, int k, const SE3& T);  // for tests
  Team& team() { return team_; }
  // What each robot sent since the last call (the team's linear algebra and the data messages).
  std::map<int, CommStats> TakeSent();
  const std::vector<int>& robots() const { return team_.robots(); }
  // The marginalized poses as they were when marginalized.
  const PoseTable& marginalized() const { return marginalized_; }

  // The window's cost and Gauss–Newton system at the current values, assembled from the robots'
  // rows (variables step-major: (k − k0)·N + rank; local coordinates [δ_t; δ_R]). For tests.
  double System(Eigen::MatrixXd* H, Eigen::VectorXd* e);

 private:
  struct StoredStep {
    std::vector<InterTimeRow> inter_time;
    std::vector<InterRobotRow> inter_robot;
    std::vector<LandmarkRow> landmark;
  };
  // The marginal prior on step first_ (Sec. V-C).
  struct MarginalPrior {
    Eigen::MatrixXd D;      // D_mod, 6N square
    Eigen::VectorXd c;      // c_mod
    double f0 = 0;          // the marginalized terms' cost at the solution of the linearization
    std::vector<SE3> x_lin; // x̂_margin, by rank
  };
  struct Linearized {
    std::vector<RobotRows> rows;  // by rank
    std::vector<double> cost;     // each robot's share of the cost, by rank
  };

  int Var(int k, int rank) const { return (k - first_) * N() + rank; }
  int N() const { return team_.size(); }
  int n() const { return 6 * N() * steps(); }
  std::vector<SE3> Values() const;
  void SetValues(const std::vector<SE3>& x);
  // The window's cost edges (rebuilt from the stored rows).
  PoseGraphCost WindowCost() const;
  // Each robot's rows of the Gauss–Newton system (and cost share) of the edges for which `keep`
  // holds plus the marginal prior, at x; with jacobians = false only the cost shares.
  Linearized Linearize(const PoseGraphCost& cost, const std::vector<SE3>& x, bool jacobians,
                       const std::function<bool(const CostEdge&)>& keep);
  // Σ of the cost shares by a tree sum, broadcast by the root.
  double TeamCost(const std::vector<double>& shares);
  void MarginalizeOldest();

  DmapOptions options_;
  Priors priors_;
  Team team_;
  SimulatedChannel<DmapDataMessage> data_;
  int first_ = 0;
  std::deque<std::vector<SE3>> x_;   // per step in the window, by rank
  std::deque<StoredStep> rows_;      // per step in the window
  std::optional<MarginalPrior> prior_;
  PoseTable marginalized_;
};

class Dmap final : public RegisteredEstimator<Dmap> {
 public:
  static constexpr std::string_view kName = "dmap";
  static constexpr std::string_view kDescription =
      "distributed MAP over a sliding window: LM with the distributed CG, marginalization (Nerurkar 2009)";
  static constexpr EstimatorTraits kTraits{.uses_landmarks = true, .distributed = true, .gives_smoothed = true};
  static constexpr bool kRunByDefault = false;
  using Options = DmapOptions;

  explicit Dmap(DmapOptions options = {}, const char* who = "dmap");
  void Reset(const Priors& priors) override;
  StepOutput Step(const StepInput& in) override;
  std::optional<PoseTable> Smoothed() const override;

 private:
  DmapOptions options_;
  const char* who_;
  std::optional<DmapWindow> window_;
};

}  // namespace mrloc
