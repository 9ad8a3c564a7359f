// The distributed conjugate gradient (DCG) of Nerurkar, Roumeliotis & Martinelli (2009),
// Sec. V-B and Table I: the team solves (H + λI) δx = e, H symmetric positive definite, with
// robot i holding the rows S_i of H and e of its own poses (Sec. V-A) and every robot holding
// the whole iterate δx. Iteration m, as in the paper's steps:
//   1  g_m = (H + λI) δx_m − e                each robot its rows S_i (no messages)
//   2  β_m = g_mᵀg_m / g_{m−1}ᵀg_{m−1}         partial sums over a tree to the root, which
//                                              broadcasts β_m (and whether ‖g_m‖ is small enough)
//   3  s_m = −g_m + β_m s_{m−1}               rows S_i (β_0 = 0: s_0 = −g_0; the printed
//                                              "s_0 = g_0" has the sign slipped)
//   4a s_mᵀg_m                                 partial sums to the root
//   4b h_m = (H + λI) s_m, s_mᵀh_m             each robot broadcasts its rows of s_m, then its
//                                              rows of h_m and the partial sum to the root
//   4c γ_m = −s_mᵀg_m / s_mᵀh_m               the root broadcasts γ_m
//   5  δx_{m+1} = δx_m + γ_m s_m              every robot, the whole vector
// With a block-Jacobi preconditioner M (mrloc's option), steps 2 and 3 use z_m = M⁻¹g_m:
// β_m = g_mᵀz_m / g_{m−1}ᵀz_{m−1} and s_m = −z_m + β_m s_{m−1}; each robot applies its own 6×6
// blocks of M⁻¹ (72 operations per block and iteration, factorizations 6³/3 + 36 per block once),
// so the messages are unchanged. The converged solution is the same; the path is not.
// It stops at step 2 when ‖g_m‖ ≤ tolerance·‖e‖ (the paper's "until g_m = 0"), or after
// max_iterations (approach 3 of Sec. VI stops after N, the team size). Per robot and complete
// iteration, with n_i = |S_i|, nnz_i the non-zeros of its rows of H and n the dimension
// (tests/estimate/test_dcg.cpp checks these counts):
//   operations  4·nnz_i + 13·n_i + 2n (two row products, six local vector steps, step 5), plus
//               1 per partial sum received, plus 2 at the root (β_m and γ_m)
//   messages    non-root: 3 partial sums of 1 number and 1 broadcast of its n_i entries of s_m;
//               root: the broadcasts of β_m with the stop flag (2 numbers), of s_m (n_i), of γ_m (1)
// Before the first iteration the team sums ‖e‖² (2·n_i operations, one partial sum each). In 1-D
// with a complete measurement graph (every robot measures every other at each of K steps) a row
// has N + 2 non-zeros and n_i = K, so a robot computes O(KN) per iteration and sends O(K)
// numbers, Table I's distributed columns.
#pragma once

#include <Eigen/SparseCore>
#include <span>
#include <string_view>
#include <vector>

#include "estimate/distributed/team.h"

namespace mrloc {

// Robot `robot`'s rows S_i of H δx = e.
struct RobotRows {
  int robot = 0;
  std::vector<int> rows;                            // global row indices, ascending
  Eigen::SparseMatrix<double, Eigen::RowMajor> H;   // rows.size() × n: those rows of H
  Eigen::VectorXd e;                                // those entries of e
};

// Preconditioning of the DCG (mrloc's option; the paper's CG has none).
enum class DcgPreconditioner {
  kNone,         // the paper's CG
  kBlockJacobi,  // M = the 6×6 diagonal blocks of H + λI: each robot inverts its own (no messages)
};
inline constexpr std::string_view kDcgPreconditionerNames[] = {"none", "block_jacobi"};
inline std::span<const std::string_view> EnumNames(DcgPreconditioner) { return kDcgPreconditionerNames; }

struct DcgOptions {
  double tolerance = 1e-12;  // stop when ‖g_m‖ ≤ this·‖e‖
  // stop after this many iterations; 0: 10n (CG ends within n in exact arithmetic; in floating
  // point, with a condition number of 1e4 and more, it needs more to reach the tolerance)
  int max_iterations = 0;
  DcgPreconditioner preconditioner = DcgPreconditioner::kNone;
};

struct DcgResult {
  Eigen::VectorXd dx;            // the solution δx (every robot holds it)
  int iterations = 0;            // iterations completed (steps 1–5)
  double relative_residual = 0;  // ‖g‖/‖e‖ at the last step 2 (or after the last iteration)
};

// Solves (H + λI) δx = e over `team`; `shares` has one entry per robot of the team, whose rows
// together are 0..n−1 exactly once (CHECK).
DcgResult DistributedConjugateGradient(const std::vector<RobotRows>& shares, int n, double lambda,
                                       const DcgOptions& options, Team* team);

}  // namespace mrloc
