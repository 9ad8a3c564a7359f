#include "estimate/distributed/gauss_jordan.h"

namespace mrloc {

Eigen::MatrixXd DistributedGaussJordan(Eigen::MatrixXd M, const std::vector<int>& owner, Team* team) {
  const long m = M.rows(), cols = M.cols();
  MRLOC_CHECK(static_cast<long>(owner.size()) == m && cols >= m, "M is " << m << "x" << cols);
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> nz = (M.array() != 0.0);
  for (long p = 0; p < m; ++p) {
    const int o = owner[static_cast<std::size_t>(p)];
    const double pivot = M(p, p);
    MRLOC_CHECK(pivot > 0, "pivot " << p << " is " << pivot << ": A is not positive definite");
    // The owner divides row p (every structural non-zero, a_pp included).
    std::vector<long> support;  // the non-zero columns right of the pivot, and in [B c]
    long divided = 0;
    for (long c = 0; c < cols; ++c) {
      if (!nz(p, c)) continue;
      M(p, c) /= pivot;
      ++divided;
      if (c != p) support.push_back(c);
    }
    M(p, p) = 1;
    team->Count(o, divided);
    // Broadcast, one message; every robot updates its rows from what it received.
    std::vector<double> row(support.size());
    for (std::size_t j = 0; j < support.size(); ++j) row[j] = M(p, support[j]);
    team->channel().Broadcast({o, 0, row}, team->robots());
    std::map<int, std::vector<double>> received;
    for (int robot : team->robots()) {
      if (robot == o) {
        received[robot] = row;
        continue;
      }
      std::vector<TeamMessage> in = team->channel().Receive(robot);
      MRLOC_CHECK(in.size() == 1, "robot " << robot << " received " << in.size() << " rows");
      received[robot] = std::move(in[0].values);
    }
    for (long j = 0; j < m; ++j) {
      if (j == p || !nz(j, p)) continue;
      const int holder = owner[static_cast<std::size_t>(j)];
      const std::vector<double>& r = received.at(holder);
      const double a = M(j, p);
      for (std::size_t q = 0; q < support.size(); ++q) {
        M(j, support[q]) -= a * r[q];
        nz(j, support[q]) = true;
      }
      M(j, p) = 0;
      nz(j, p) = false;
      team->Count(holder, 2 * static_cast<long>(support.size()));
    }
  }
  return M.rightCols(cols - m);
}

}  // namespace mrloc
