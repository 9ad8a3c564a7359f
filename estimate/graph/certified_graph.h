// A measurement graph as SE-Sync's problem (solvers/sync_problem.h), and its certified solve
// (solvers/certified.h): rpgo's `solver: certified`.
//
// Every edge must be a pose edge (prior, inter-time, a pose row of inter-robot): SE-Sync's
// relaxation covers relative poses only; an InputError names the first other edge. Weights are
// chordal.h's (unit: κ = τ = 1; covariance: κ = 3 / (2 tr Σ_φφ), τ = 3 / tr Σ_ρρ).
//
// The grounded node is node 0 of the problem, and the gauge is fixed there afterwards (SE-Sync
// solves up to a global rigid motion). Under covariance weighting a prior known exactly (no
// covariance in initial.csv, or one no wider than known_prior_sigma on every axis: a g2o
// import's anchor) is a constraint, not a weight of 1/σ²: its node is merged into the grounded
// node as a frame rigidly attached to it at the prior's pose, its edges rewritten (R̃ ← R_P R̃,
// t̃ ← t_P + R_P t̃ at the start of an edge; R̃ ← R̃R_Pᵀ, s̃ ← t_P at its end), and an edge between
// two merged ends is the constant it then is. (Weights of 10¹² would wreck the conditioning of
// the relaxation and of its certificate.)
//
// A planar graph (every rotation about z, every translation in the plane, to 1e-9) is solved in
// d = 2: the relaxation of the planar problem, whose optimum is the 3-D objective's among
// planar estimates.
#pragma once

#include <vector>

#include "estimate/graph/graph.h"
#include "estimate/solvers/certified.h"

namespace mrloc {

struct GraphSync {
  std::vector<SyncEdge> edges;  // over problem nodes 0..n−1; 0 is the grounded node
  int n = 0;
  int d = 3;
  std::vector<int> node;        // graph node → problem node
  std::vector<SE3> offset;      // graph node's value = problem node's · offset (identity unless merged)
  double constant = 0;          // F of the edges whose both ends were merged
};
GraphSync BuildSync(const MeasurementGraph& graph, const CostOptions& options = {});

// The certified estimate of every node of `graph` (aligned with graph.nodes(); the grounded
// node is Identity), starting the staircase from `start`'s rotations (aligned likewise, e.g.
// ChordalValues). *result gets the solve's report; its objectives include `constant`.
std::vector<SE3> SolveGraphCertified(const MeasurementGraph& graph, const std::vector<SE3>& start,
                                     const CostOptions& cost, const CertifiedOptions& options,
                                     CertifiedResult* result);

// SE-Sync's objective F of values aligned with graph.nodes() (its pose edges, chordal.h's
// weights), for comparing any solver's estimate with the certified one.
double SyncObjectiveOf(const MeasurementGraph& graph, const std::vector<SE3>& values, const CostOptions& options = {});

}  // namespace mrloc
