// The Cramér–Rao lower bound of a measurement set (`mrloc crlb`, docs/formats.md §4): the
// inverse of the Fisher information of the batch problem at the true poses (truth.csv). With
// Gaussian noise of the sets' covariances, the whitened residuals r_w = W r (graph.h) have unit
// covariance, so the information is J_wᵀJ_w at the truth, over every node, every measurement and
// the priors (initial.csv's covariance, or known_prior_sigma where it has none).
//
// The filtering bound, for causal estimators: at step k, the information of G(k) (only the
// measurements up to k), marginal of each robot's node (i, k). It is computed by the information
// recursion over the steps (exact, since G(k) reaches the past only through step k−1): O(N³)
// per step for N robots, instead of a factorization of the whole of G(k) per step. The smoothing bound: G(K), marginal
// of every node. Each is reported as √tr of the position covariance (m; the world frame and the
// body frame give the same trace) and of the orientation covariance (rad), comparable with the
// std √tr Cov(e) of summary.csv.
#pragma once

#include <vector>

#include "estimate/graph/graph.h"

namespace mrloc {

struct CrlbRow {
  PoseId id;
  double position = 0;     // √tr Cov(t), m
  double orientation = 0;  // √tr Cov(φ), rad
  Mat6 covariance = Mat6::Zero();  // of ξ in T_0i(k)·Exp(ξ)
};

struct CrlbOptions {
  bool smoothed = false;           // the smoothing bound (all measurements) instead of filtering
  double known_prior_sigma = CostOptions{}.known_prior_sigma;  // m, rad: an initial pose without a covariance
};

// Needs truth for every node and a covariance on every measurement: InputError otherwise.
// `progress(k, K)` is called after each step (may be empty).
std::vector<CrlbRow> Crlb(const MeasurementSet& set, const CrlbOptions& options,
                          const std::function<void(int, int)>& progress = {});

}  // namespace mrloc
