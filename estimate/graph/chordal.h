// Chordal initialization of a pose graph (Carlone, Tron, Daniilidis and Dellaert, "Initialization
// techniques for 3D SLAM: a survey on rotation estimation and its use in pose graph optimization",
// ICRA 2015; the start of SE-Sync, Rosen et al., IJRR 2019, Sec. 5): the rotations from the
// linear relaxation
//   min Σ_e κ_e ‖R_v − R_u R̃_e‖²_F   over R ∈ R^{3×3} per node, the grounded node held at I,
// each projected to SO(3) (the nearest rotation, by SVD); then the translations by linear least
// squares, min Σ_e τ_e ‖t_v − t_u − R_u t̃_e‖², with those rotations. Two sparse Cholesky solves;
// no warm start, so no local minimum of the nonlinear cost to fall into.
#pragma once

#include <vector>

#include "estimate/graph/graph.h"

namespace mrloc {

// The chordal estimate of every node of `graph` (aligned with graph.nodes(); the grounded node is
// Identity). Every edge must be a pose (prior, inter-time, a pose row of inter-robot): an
// InputError naming the first other one. Weights: with unit weighting κ = τ = 1; with covariance
// weighting SE-Sync's isotropic ones, κ = 3 / (2 tr Σ_φφ) and τ = 3 / tr Σ_ρρ, of each edge's
// covariance (WeightingCovariance). An InputError when a node has no path of pose edges to the
// grounded node (its rotation is then undetermined).
std::vector<SE3> ChordalValues(const MeasurementGraph& graph, const CostOptions& options = {});

// The isotropic weights of a pose edge, as above (shared with certified_graph.h).
struct ChordalWeights {
  double kappa = 1, tau = 1;
};
ChordalWeights ChordalWeightsOf(const Edge& e, const CostOptions& options);
// e's pose measurement; an InputError, "`who` covers pose edges only; …" naming e, for any other.
const PoseMeasurement& PoseEdgeOf(const Edge& e, std::string_view who);

}  // namespace mrloc
