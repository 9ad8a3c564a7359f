// The linear solve of a star-shaped graph's damped normal equations: node 0 (robot i of a D-RPGO
// or D-EPGO local graph) joined to leaves (its neighbours) and to fixed frames, never leaf to
// leaf. H is then an arrow of 6×6 blocks, and eliminating the leaves onto node 0 makes no fill:
// a few 6×6 LDLᵀ factorizations instead of one Cholesky of the whole (6n)² matrix. Shared by
// both Levenberg–Marquardt solvers (levenberg_marquardt.h, epgo_levenberg_marquardt.h).
// tests/estimate/test_arrow_solve.cpp checks it against a dense Cholesky.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "estimate/lie/types.h"

namespace mrloc {

// The most nodes SolveArrow takes (the LMs' dense limit, 60 unknowns).
inline constexpr int kArrowMaxNodes = 10;

// Whether every edge between two free nodes (ends ≠ kGroundedIndex) touches node 0. Any edge
// type with int members u and v.
template <class Edge>
bool IsStar(const std::vector<Edge>& edges) {
  return std::all_of(edges.begin(), edges.end(), [](const Edge& e) {
    return e.u < 0 || e.v < 0 || std::min(e.u, e.v) == 0;
  });
}

// Solves (H + diag(diag_add)) δ = −g for an arrow H of n = g.size() / 6 ≤ kArrowMaxNodes nodes,
// given its lower triangle, dense (the upper triangle and the leaf-to-leaf blocks are not read).
// With A_jj = L_j D_j L_jᵀ, Z_j = H_0j L_j⁻ᵀ and c_j = L_j⁻¹g_j, node 0 solves
// (A_00 − Σ Z_j D_j⁻¹ Z_jᵀ) δ_0 = −(g_0 − Σ Z_j D_j⁻¹ c_j), and δ_j = −L_j⁻ᵀD_j⁻¹(c_j + Z_jᵀδ_0).
// False where the damped matrix is not positive definite, as a full Cholesky would report.
bool SolveArrow(const Eigen::MatrixXd& H, const Eigen::VectorXd& diag_add, const Eigen::VectorXd& g,
                Eigen::VectorXd* delta);

}  // namespace mrloc
