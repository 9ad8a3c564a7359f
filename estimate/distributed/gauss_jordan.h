// The distributed Gauss–Jordan elimination of Nerurkar, Roumeliotis & Martinelli (2009),
// Sec. V-C, Alg. 2: the augmented matrix M = [A  B  c], A symmetric positive definite and m×m,
// is reduced to [I  A⁻¹B  A⁻¹c] without pivoting (stable for A SPD, Golub & Van Loan), each row
// held and updated by the robot that owns it. For every pivot p = 0..m−1:
//   - its owner divides row p by a_pp: one operation per structural non-zero of the row;
//   - it broadcasts the row's non-zeros right of a_pp and in [B c] (the entries left of the
//     pivot are zero, a_pp is now 1): one message;
//   - every robot subtracts a_jp × row p from each of its rows j ≠ p with a_jp ≠ 0:
//     2 operations per broadcast entry.
// Structural non-zeros are tracked with fill-in, so a sparse B stays sparse where it can.
// In 1-D with a complete measurement graph (A dense, B diagonal, one row per robot) pivot i
// (1-based) costs its owner N + 2 operations to divide and N + 1 numbers to broadcast, and every
// other robot 2(N + 1) to update: Alg. 2's counts. Alg. 2 as printed loops i = 1..N−1 and charges
// 2N + 3 per update; the last pivot is needed too (row N is not yet divided, and rows 1..N−1
// still hold column N), and the update touches the N + 1 broadcast entries.
// tests/estimate/test_gauss_jordan.cpp checks the result against A⁻¹[B c] and these counts.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimate/distributed/team.h"

namespace mrloc {

// Returns the right part [A⁻¹B  A⁻¹c] (m × (cols − m)) of M = [A  B  c] reduced; row p of M
// belongs to robot owner[p]. An InternalError (CHECK) if a pivot is not positive.
Eigen::MatrixXd DistributedGaussJordan(Eigen::MatrixXd M, const std::vector<int>& owner, Team* team);

}  // namespace mrloc
