#include "datasets/io/covariance_io.h"

#include "estimate/common/error.h"

namespace mrloc {

const std::vector<std::string>& CovarianceColumns() {
  static const std::vector<std::string> names = [] {
    const char* ax[6] = {"x", "y", "z", "rx", "ry", "rz"};
    std::vector<std::string> n;
    for (int r = 0; r < 6; ++r)
      for (int c = r; c < 6; ++c) n.push_back(std::string("cov_") + ax[r] + "_" + ax[c]);
    return n;
  }();
  return names;
}

bool HasCovarianceColumns(const CsvReader& r, std::size_t base) {
  const auto& h = r.header();
  const auto& cov = CovarianceColumns();
  bool block = h.size() >= base + cov.size();
  for (std::size_t i = 0; block && i < cov.size(); ++i) block = h[base + i] == cov[i];
  if (block) return true;
  // Other trailing columns are allowed and ignored (§2), but a misspelt covariance block is not.
  for (std::size_t i = base; i < h.size(); ++i)
    if (h[i].rfind("cov_", 0) == 0)
      throw InputError(r.path(), 1, "column '" + h[i] + "': covariance columns are the 21 cov_x_x,...,cov_rz_rz, " +
                                        "in that order, right after the file's own columns (docs/formats.md §2.1)");
  return false;
}

Covariance ReadCovarianceCells(const CsvReader& r, std::size_t base, int dim) {
  const int n = TriangleCells(dim);
  std::vector<double> cells;
  for (int i = 0; i < 21; ++i) {
    const std::size_t col = base + static_cast<std::size_t>(i);
    if (i < n) {
      if (r.Empty(col)) r.Fail("column '" + CovarianceColumns()[i] + "' is empty: a file with covariance columns fills them on every row");
      cells.push_back(r.Double(col));
    } else if (!r.Empty(col)) {
      r.Fail("column '" + CovarianceColumns()[i] + "' must be empty: a " + std::to_string(dim) + "x" +
             std::to_string(dim) + " covariance has " + std::to_string(n) + " cells");
    }
  }
  Covariance cov = FromUpperTriangle(cells, dim);
  if (const std::string why = CovarianceProblem(cov, dim); !why.empty()) r.Fail(why);
  return cov;
}

void AppendCovarianceCells(CsvLineWriter& w, const Covariance& cov) {
  const std::vector<double> cells = UpperTriangle(cov);
  for (std::size_t i = 0; i < 21; ++i)
    if (i < cells.size()) w.Double(cells[i]);
    else w.Empty();
}

}  // namespace mrloc
