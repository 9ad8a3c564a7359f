// The optional covariance columns of the measurement-set files (docs/formats.md §2.1): 21
// columns cov_x_x, cov_x_y, …, cov_rz_rz right after a file's own columns, on every row or on
// none. A pose row fills all 21 (the upper triangle of the 6×6 covariance of ξ = [ρ; φ], axes
// x,y,z,rx,ry,rz, row by row); a row of a type with a smaller tangent space fills the first
// TriangleCells(dim) cells with the upper triangle of its own dim×dim block (estimate/graph/
// noise.h) and leaves the others empty.
#pragma once

#include <string>
#include <vector>

#include "datasets/io/csv.h"
#include "estimate/graph/noise.h"

namespace mrloc {

// cov_x_x, cov_x_y, ..., cov_rz_rz.
const std::vector<std::string>& CovarianceColumns();

// Whether the header has the covariance columns right after its first `base` columns. Other
// trailing columns are ignored; a column named cov_* outside that block is an InputError.
bool HasCovarianceColumns(const CsvReader& r, std::size_t base);

// The dim×dim covariance of the current row from cells base..base+20; an InputError at the row
// when a needed cell is empty, an unused one is filled, or the matrix is not symmetric positive
// definite and finite.
Covariance ReadCovarianceCells(const CsvReader& r, std::size_t base, int dim);

// The 21 cells of `cov` (dim ≤ 6).
void AppendCovarianceCells(CsvLineWriter& w, const Covariance& cov);

// Whether every row has a covariance (and there is at least one row): then a writer writes the
// columns. A writer given rows of which only some have one writes none.
template <class Rows>
bool EveryRowHasCovariance(const Rows& rows) {
  for (const auto& r : rows)
    if (r.cov.size() == 0) return false;
  return !rows.empty();
}

}  // namespace mrloc
