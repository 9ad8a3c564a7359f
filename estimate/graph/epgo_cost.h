// The cost of Euclidean pose-graph optimization (EPGO), Knuth & Barooah Sec. 5.1, eq. (8)–(9):
// node orientations are unit quaternions q_u (Hamilton, [w; x, y, z]), and each edge e ▷ (u, v)
// has a vector error g_e of its type, scaled by P_e = W_eᵀW_e:
//
//   f = ½ Σ_e ‖W_e g_e‖²                                  (½ of eq. (8); the minimizer is the same)
//
//   pose         g = [q_u⁻¹ ⊗ q_v ⊗ q̂⁻¹ − 1 ; C(q_u)ᵀ(t_v − t_u) − t̂]     (4 + 3, eq. (9))
//   orientation  g = q_u⁻¹ ⊗ q_v ⊗ q̂⁻¹ − 1                               (4, eq. (9))
//   position     g = C(q_u)ᵀ(t_v − t_u) − t̂                              (3, eq. (9))
//   bearing      g = y/‖y‖ − τ̂,  y = C(q_u)ᵀ(t_v − t_u)                 (3; mrloc's choice)
//   distance     g = ‖t_v − t_u‖ − δ̂                                     (1; mrloc's choice)
//
// "1" is the identity quaternion [1; 0, 0, 0]. Eq. (9) gives the pose and position errors only;
// the bearing and distance errors are the Euclidean differences of the same quantities.
// For a small rotation error of angle θ, q_u⁻¹⊗q_v⊗q̂⁻¹ = [cos θ/2; sin θ/2·n], so ‖g_R‖² =
// 2 − 2cos(θ/2) ≈ θ²/4: with unit P_e, EPGO weighs rotation errors a quarter as much as RPGO's
// ‖Log‖² (eq. 4). That is part of Remark 1: the estimate depends on the parameterization.
//
// Signs (Remark 1). q and −q are the same rotation, but g_R is not: q_u⁻¹⊗q_v⊗q̂⁻¹ near −1 has
// ‖g_R‖ ≈ 2 and is a *maximum* of the rotation term, with zero gradient. mrloc's rule: a solve
// first gives every measured quaternion q̂ the sign for which the w of q_u⁻¹⊗q_v⊗q̂⁻¹ at the start
// values is ≥ 0 (AlignSigns), and keeps it for the solve. The result then does not depend on the
// signs of initial.csv, of the measurements or of the start values; it still depends on the
// quaternion parameterization through g itself.
//
// P_e (mrloc's derivation; the paper leaves P_e open). Unit weighting: P_e = I, the papers'
// case. Covariance weighting, for a measurement with tangent error ξ = [ρ; φ] of covariance Σ
// (T̂ = T·Exp(ξ), formats.md §2.1): at the truth g_xyz ≈ −½R̂φ and g_t ≈ −R̂ρ, so
// ξ = M [g_xyz; g_t] with M = [0, −R̂ᵀ; −2R̂ᵀ, 0], and W = L·M on those six entries (LᵀL = Σ⁻¹).
// g_w = cos(θ/2) − 1 is second order, so the noise model gives it no weight; it gets the mean
// weight of the vector part, √(tr(W_xyzᵀW_xyz)/3), so that P_e > 0 as eq. (8) asks and −1 stays a
// maximum. Orientation: the same without g_t. Position: W = L. Bearing: W = L·B(τ̂)ᵀ (2 × 3,
// noise.h's tangent basis). Distance: W = 1/σ. A prior edge without a covariance gets
// known_prior_sigma, as for rpgo.
//
// Local coordinates of a node (the minimal parameterization of Sec. 5.1, as in Kümmerle et al.
// 2011): δ = [δ_t; δ_v], t ← t + δ_t and q ← q ⊗ [√(1 − ‖δ_v‖²); δ_v], renormalized (Plus).
// The Jacobians below are with respect to δ at 0; tests/estimate/test_epgo.cpp checks them
// against central differences of Plus.
#pragma once

#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "estimate/graph/graph.h"

namespace mrloc {

// An EPGO node value. The quaternion's sign is part of the value (see above).
struct QuatPose {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Vec3 t = Vec3::Zero();

  static QuatPose FromSE3(const SE3& T);  // qw >= 0 (SO3::ToQuaternion)
  SE3 ToSE3() const;
};

// x ⊞ δ, δ = [δ_t; δ_v] (see above). ‖δ_v‖ > 1 is clamped to the unit sphere.
QuatPose Plus(const QuatPose& x, const Vec6& delta);
// x ⊗ U: the pose of U's frame when x is the pose of its parent (dead reckoning).
QuatPose Compose(const QuatPose& x, const SE3& U);

using EpgoWeight = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 7>;

struct EpgoEdge {
  int u = kGroundedIndex;  // either end, not both, may be a known frame (cost.h)
  int v = 0;
  Measurement z;
  Eigen::Quaterniond q_hat = Eigen::Quaterniond::Identity();  // pose, orientation: q̂ (AlignSigns)
  QuatPose fixed;          // the known frame's value
  EpgoWeight W{};          // empty: P_e = I
};

// Rows of g (before W) for each type: pose 7, orientation 4, position 3, bearing 3, distance 1.
int EpgoErrorDim(MeasurementType type);

struct EpgoResidual {
  int dim = 0;                                          // rows of W·g
  Eigen::Matrix<double, 7, 1> r = Eigen::Matrix<double, 7, 1>::Zero();
  Eigen::Matrix<double, 7, 6> J_u = Eigen::Matrix<double, 7, 6>::Zero();  // d r / d δ_u
  Eigen::Matrix<double, 7, 6> J_v = Eigen::Matrix<double, 7, 6>::Zero();
};

// W·g_e and, optionally, its Jacobians; a fixed end's argument is ignored (e.fixed is used) and
// its Jacobian is zero. Where t_u = t_v a bearing uses the direction 0, as cost.h.
void EvaluateEpgoEdge(const EpgoEdge& e, const QuatPose& x_u, const QuatPose& x_v, bool jacobians,
                      EpgoResidual* out);

// The sign rule (see above) for one edge at values x_u, x_v (a fixed end's argument is ignored).
void AlignSign(EpgoEdge* e, const QuatPose& x_u, const QuatPose& x_v);
// A bound on the size of W·g's entries' operands, as cost.h's ResidualScale, for rounding bounds.
double EpgoResidualScale(const EpgoEdge& e, const QuatPose& x_u, const QuatPose& x_v);

class EpgoCost {
 public:
  EpgoCost(int num_nodes, std::vector<EpgoEdge> edges);
  int num_nodes() const { return num_nodes_; }
  const std::vector<EpgoEdge>& edges() const { return edges_; }
  // ½ Σ_e ‖W_e g_e‖².
  double Cost(std::span<const QuatPose> x) const;
  // The sign rule (see above), at values x.
  void AlignSigns(std::span<const QuatPose> x);

 private:
  int num_nodes_;
  std::vector<EpgoEdge> edges_;
};

struct EpgoCostOptions {
  Weighting weighting = Weighting::kUnit;  // unit: P_e = I (the paper's case); covariance: above
  double known_prior_sigma = CostOptions{}.known_prior_sigma;  // a prior without a covariance
};

struct EpgoGraphCost {
  EpgoCost cost;
  std::vector<int> variable;  // node index → variable index, as GraphCost
};

// Graph edge `edge` between variables u and v (kGroundedIndex: its known frame), with its P_e.
EpgoEdge ToEpgoEdge(const Edge& edge, int u, int v, const EpgoCostOptions& options);

// EPGO's cost over G(k): the variables and edges of BuildCost (graph.h), each edge with its P_e.
// With covariance weighting, an InputError names the first non-prior edge without a covariance.
EpgoGraphCost BuildEpgoCost(const MeasurementGraph& graph, const EpgoCostOptions& options);

}  // namespace mrloc
