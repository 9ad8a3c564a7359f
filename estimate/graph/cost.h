// The cost of Knuth & Barooah eq. (3)–(4) (docs/estimators.md; unit weights, the paper's cost): for an edge
// e ▷ (u, v) with measurement M̂, c_e = ½‖r_e‖² with the residual r_e of its type:
//
//   pose         r = [R_uᵀ(t_v − t_u) − t̂ ; Log(R̂ᵀ R_uᵀ R_v)]       (6)
//   orientation  r = Log(R̂ᵀ R_uᵀ R_v)                                (3)   ‖r‖ = d(R̂, R_uᵀR_v)
//   position     r = R_uᵀ(t_v − t_u) − t̂                              (3)
//   bearing      r = R_uᵀ(t_v − t_u) − τ̂ ‖t_v − t_u‖                 (3)
//   distance     r = ‖t_v − t_u‖ − δ̂                                  (1)
//
// Edges from the grounded node 0 are pose edges with R_0 = I, t_0 = 0. A landmark with a known
// position p_ℓ is a known frame (I, p_ℓ) at the v end of a position, bearing or distance edge
// (Sec. 8: "landmarks are effectively grounded nodes"); its value is not a variable.
//
// Variables live on (SO(3) × R³)ⁿ with the retraction of eq. (6): R ← R·Exp(δ_R), t ← t + δ_t
// (the product manifold, not SE(3)). Local coordinates of node u are [δ_t; δ_R]; the Riemannian
// gradient of Prop. 1 is grad f(R_u) = R_u·hat(g_R), grad f(t_u) = g_t with [g_t; g_R] =
// Σ_e J_eᵀ r_e, and ‖grad f‖² = Σ_u ‖g_t‖² + ‖g_R‖² is the paper's norm (½Tr for the rotation part).
// The constants 2 and 4 printed in App. D do not follow from the ½ in eq. (4); these derivatives
// do, and tests/estimate/test_cost.cpp checks them against finite differences along geodesics.
//
// Degenerate geometry: where t_u = t_v, bearing and distance costs are not differentiable.
// mrloc then uses the direction u = 0 in place of (t_v − t_u)/‖t_v − t_u‖: the residual stays
// defined (−τ̂·0 and −δ̂), the translation Jacobian of the ‖·‖ term is zero, and nothing is NaN.
#pragma once

#include <span>
#include <vector>

#include "estimate/graph/measurement.h"
#include "estimate/graph/noise.h"

namespace mrloc {

// How a bearing edge's residual is formed.
enum class BearingResidual {
  kPaper,  // eq. (4): R_uᵀ(t_v − t_u) − τ̂‖t_v − t_u‖ (3 entries; grows with the distance)
  kAngle,  // θ·v/‖v‖, v = B(τ̂)ᵀu, u = R_uᵀ(t_v − t_u)/‖t_v − t_u‖, θ = ∠(τ̂, u) (2 entries; ≈ v, noise.h)
};
inline constexpr std::string_view kBearingResidualNames[] = {"paper", "angle"};
inline std::span<const std::string_view> EnumNames(BearingResidual) { return kBearingResidualNames; }

// How residuals are weighted (docs/estimators.md, weighted estimation).
enum class Weighting {
  kUnit,        // ½‖r‖², the papers' cost
  kCovariance,  // ½ rᵀ Cov(r)⁻¹ r, from each measurement's covariance (formats.md §2.1)
};
inline constexpr std::string_view kWeightingNames[] = {"unit", "covariance"};
inline std::span<const std::string_view> EnumNames(Weighting) { return kWeightingNames; }

// Index of a known (fixed) frame in a CostEdge: the grounded node or a landmark.
inline constexpr int kGroundedIndex = -1;

// Edge e ▷ (u, v) between variables u and v (indices into the values). Either end, not both,
// may be kGroundedIndex: a known frame whose value is `fixed`, Identity for the grounded node 0
// and (I, p_ℓ) for a landmark.
struct CostEdge {
  int u = kGroundedIndex;
  int v = 0;
  Measurement z;
  SE3 fixed = SE3::Identity();  // maps points in the fixed frame into frame 0
  BearingResidual bearing = BearingResidual::kPaper;  // bearing edges only
  // W, so that the residual is W·r and c_e = ½‖W r‖² = ½ rᵀ Cov(r)⁻¹ r; empty: unit weights.
  Covariance whiten{};
};

// The value of end u (or v) of e: e.fixed for a fixed end, else x[index].
inline const SE3& ValueU(const CostEdge& e, std::span<const SE3> x) {
  return e.u == kGroundedIndex ? e.fixed : x[e.u];
}
inline const SE3& ValueV(const CostEdge& e, std::span<const SE3> x) {
  return e.v == kGroundedIndex ? e.fixed : x[e.v];
}

using Mat66 = Eigen::Matrix<double, 6, 6>;

// r_e (first `dim` entries: W·r when the edge is whitened) and, optionally, its Jacobians wrt
// [δ_t; δ_R] of u and of v.
struct EdgeResidual {
  int dim = 0;
  Vec6 r = Vec6::Zero();
  Mat66 J_u = Mat66::Zero();  // rows 0..dim-1 used
  Mat66 J_v = Mat66::Zero();
};

// A fixed end's argument is ignored (e.fixed is used) and its Jacobian is zero.
void EvaluateEdge(const CostEdge& e, const SE3& x_u, const SE3& x_v, bool jacobians,
                  EdgeResidual* out);

// c_e = ½‖r_e‖²; for an unweighted edge with the paper's residual without the residual vector:
// the rotation part as ½θ² with θ from SO3::Angle, which needs no Log. Equal to ½‖r_e‖² up to
// rounding.
double EdgeCost(const CostEdge& e, const SE3& x_u, const SE3& x_v);

// Residual dimension of a measurement type: 6, 3, 3, 3, 1 (an angle bearing residual has 2).
int ResidualDim(MeasurementType type);

// Retraction of eq. (6): (R·Exp(δ_R), t + δ_t) for δ = [δ_t; δ_R].
SE3 Retract(const SE3& x, const Vec6& delta);

// f = Σ_e c_e over the edges, on `num_nodes` free variables.
class PoseGraphCost {
 public:
  PoseGraphCost(int num_nodes, std::vector<CostEdge> edges);

  int num_nodes() const { return num_nodes_; }
  const std::vector<CostEdge>& edges() const { return edges_; }

  double Cost(std::span<const SE3> x) const;
  // Fills grad (resized to num_nodes) with [g_t; g_R] per node; returns the cost. If `rounding`
  // is given, it receives a bound on the rounding error of f at x: the residuals are differences
  // of terms as large as the positions and measurements, so f is only as accurate as
  // Σ_e ‖r_e‖·ε·(1 + ‖t_u‖ + ‖t_v‖ + ‖ẑ‖), which can be far above ε·f as f → 0.
  // If `grad_rounding` is given, it receives a bound on the rounding error of ‖grad f‖:
  // Σ_e ‖J_e‖·ε·scale_e. A solve cannot drive ‖grad f‖ below it (with covariance weighting it
  // can exceed a fixed ε by far: a known prior's weight is 1/σ² = 1e12), so the solvers stop
  // there too.
  double CostAndGradient(std::span<const SE3> x, std::vector<Vec6>* grad,
                         double* rounding = nullptr, double* grad_rounding = nullptr) const;

 private:
  int num_nodes_;
  std::vector<CostEdge> edges_;
};

// The scale of the terms behind an edge's residual (positions and the measurement), for the
// rounding bound above. x_u, x_v are the ends' values (ValueU, ValueV).
double ResidualScale(const CostEdge& e, const SE3& x_u, const SE3& x_v);
// The measurement's part of it: ‖t̂‖ (pose, position), d̂ (distance), else 1.
double MeasurementScale(const Measurement& z);

// ‖grad f‖ in the paper's metric.
double GradientNorm(const std::vector<Vec6>& grad);

}  // namespace mrloc
