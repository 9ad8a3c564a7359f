// Robot i's local measurement graph G_i(k) of Knuth & Barooah Sec. 4, solved by Algorithm 1:
// nodes {0, i} ∪ N_i(k); a pose edge (0, j) carrying the prior T̂_0j(k) for each j in {i} ∪ N_i(k);
// every inter-robot measurement at k between i and a neighbour; and every landmark sighting of i
// at k, as an edge to a grounded node of known value (I, p_0l) (Sec. 8). Shared by drpgo (with
// neighbours) and dr with landmarks (without).
#pragma once

#include <map>
#include <span>

#include "estimate/estimator.h"
#include "estimate/solvers/gradient_descent.h"

namespace mrloc {

// The options of a solve of G_i(k), shared by drpgo and dr (with landmarks).
struct LocalGraphOptions {
  // Algorithm 1 on each G_i(k): alpha, beta, sigma, epsilon, max_iterations, max_backtracks,
  // with the defaults and rationale of gradient_descent.h.
  GradientDescentOptions descent;
  // rad; > 0: leave out landmark sightings whose direction is further than this from the one
  // predicted by the robot's prior (graph/gate.h); 0: use every sighting, as the paper does
  double landmark_gate = 0;

  // Throws UsageError naming the first bad field; `who` names the estimator.
  void Validate(const char* who) const;
  void VisitFields(FieldVisitor& v) {
    descent.VisitFields(v);
    v("landmark_gate", landmark_gate);
  }
};

struct LocalGraph {
  int robot = 0;
  SE3 T_0i_prior;                          // T̂_0i(k): maps points in frame i(k) into frame 0
  std::map<int, SE3> neighbour_prior;      // j → T̂_0j(k), j ≠ i
  std::span<const InterRobotRow> edges;    // between i and its neighbours, either direction
  std::span<const LandmarkRow> landmarks;  // i's own landmark sightings at k
};

// Whether the graph has anything beyond i's prior (else the solution is the prior).
bool HasMeasurements(const LocalGraph& g);

// Algorithm 1 on G_i(k) from the priors; writes robot i's solution into *T_0i.
SolveSummary SolveLocalGraph(const LocalGraph& g, const GradientDescentOptions& options, SE3* T_0i);

}  // namespace mrloc
