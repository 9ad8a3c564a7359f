// An outlier gate for landmark sightings. Real recordings misread barcodes now and then (MR.CLAM
// Dataset 7: 8 of 16,067 landmark bearings are off by more than 0.5 rad, some by π), and with the
// paper's unweighted cost one such sighting pulls a robot by about its range. A sighting of a
// direction (bearing or position) is gated by the angle between the measured direction and the one
// predicted from the robot's current estimate; distances are not gated.
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "estimate/graph/graph.h"
#include "estimate/graph/measurement_set.h"

namespace mrloc {

// Whether sighting r passes a gate of `max_angle` rad with robot pose T_0i; max_angle <= 0: every
// sighting passes. A sighting from the landmark's own position cannot be gated and passes.
bool LandmarkGatePasses(const LandmarkRow& r, const SE3& T_0i, double max_angle);

// The sightings of `rows` that pass the gate against their observer's pose pose_of(observer),
// appended to *kept in order; returns how many were left out. The one gate loop every estimator
// uses.
long GateLandmarks(std::span<const LandmarkRow> rows, const std::function<const SE3&(int)>& pose_of,
                   double max_angle, std::vector<LandmarkRow>* kept);

// Throws UsageError unless 0 <= gate <= π; `who` names the estimator.
void ValidateLandmarkGate(double gate, const char* who);

// The χ² gate (docs/estimators.md, "Outlier rejection"): the Mahalanobis distance d² = rᵀS⁻¹r of
// edge e's residual r (cost.h; a bearing in its tangent-plane angle form) at the predicted ends
// T_0u, T_0v, with
//   S = A Σ_z Aᵀ + J_u B_u P_u B_uᵀ J_uᵀ + J_v B_v P_v B_vᵀ J_vᵀ,
// Σ_z the row's covariance (e.cov; it must have one), A = diag(R̂, I) for a pose (r ≈ Aξ at the
// truth) and I otherwise, P the ends' covariances of ξ in T·Exp(ξ) and B = diag(R, I) their map
// to the retraction's [δt; δR]. A known end (the grounded node, a landmark) passes P = 0. The row
// passes a gate of quantile p when d² ≤ χ²_d(p), d = dim r.
double GateDistanceSquared(const Edge& e, const SE3& T_0u, const Mat6& P_u, const SE3& T_0v, const Mat6& P_v,
                           int* dim = nullptr);
bool Chi2GatePasses(const Edge& e, const SE3& T_0u, const Mat6& P_u, const SE3& T_0v, const Mat6& P_v, double p);
// Throws UsageError unless p is 0 (off) or in (0, 1).
void ValidateChi2Gate(double p, const char* who);

}  // namespace mrloc
