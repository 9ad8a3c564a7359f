#include "estimate/distributed/dcg.h"

#include <cmath>

#include <Eigen/Cholesky>

namespace mrloc {

namespace {

// One robot's DCG state.
struct Agent {
  const RobotRows* share = nullptr;
  Eigen::VectorXd g, z, s;         // its rows of g_m, z_m = M⁻¹g_m (preconditioned only) and s_m
  std::vector<Eigen::LLT<Mat6>> blocks;  // block Jacobi: its diagonal blocks of H + λI, factored
  Eigen::VectorXd s_full, dx;      // its copies of s_m (from the broadcasts) and of δx_m
};

double Dot(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return a.dot(b); }

}  // namespace

DcgResult DistributedConjugateGradient(const std::vector<RobotRows>& shares, int n, double lambda,
                                       const DcgOptions& options, Team* team) {
  MRLOC_CHECK(static_cast<int>(shares.size()) == team->size(), "one share per robot");
  std::vector<Agent> agents(shares.size());
  std::vector<int> covered(n, 0);
  for (const RobotRows& share : shares) {
    const std::size_t r = static_cast<std::size_t>(team->Rank(share.robot));
    MRLOC_CHECK(share.H.rows() == static_cast<long>(share.rows.size()) && share.H.cols() == n &&
                    share.e.size() == share.H.rows(), "robot " << share.robot << ": rows of the wrong size");
    for (int row : share.rows) ++covered[row];
    agents[r].share = &share;
    agents[r].g = Eigen::VectorXd::Zero(share.H.rows());
    agents[r].s = Eigen::VectorXd::Zero(share.H.rows());
    agents[r].s_full = Eigen::VectorXd::Zero(n);
    agents[r].dx = Eigen::VectorXd::Zero(n);
  }
  for (int row = 0; row < n; ++row) MRLOC_CHECK(covered[row] == 1, "row " << row << " held " << covered[row] << " times");
  const int N = team->size();
  auto robot = [&](std::size_t r) { return agents[r].share->robot; };
  auto local = [&](std::size_t r) { return static_cast<long>(agents[r].share->rows.size()); };
  auto nnz = [&](std::size_t r) { return static_cast<long>(agents[r].share->H.nonZeros()); };
  // Sums one partial per robot to the root (no broadcast); returns the total.
  auto reduce = [&](auto&& partial_of) {
    std::vector<std::vector<double>> partial(agents.size());
    for (std::size_t r = 0; r < agents.size(); ++r) {
      partial[r] = {partial_of(r)};
      team->Count(robot(r), 2 * local(r));
    }
    return team->TreeSum(std::move(partial), false)[0];
  };

  const bool precondition = options.preconditioner == DcgPreconditioner::kBlockJacobi;
  if (precondition) {
    for (std::size_t r = 0; r < agents.size(); ++r) {
      Agent& a = agents[r];
      MRLOC_CHECK(local(r) % 6 == 0, "block Jacobi needs rows in blocks of 6");
      const Eigen::MatrixXd rows = a.share->H;  // its rows, dense (once per solve)
      for (long b = 0; b < local(r) / 6; ++b) {
        const int col = a.share->rows[static_cast<std::size_t>(6 * b)];
        Mat6 D = rows.block<6, 6>(6 * b, col) + lambda * Mat6::Identity();
        a.blocks.emplace_back(D);
        MRLOC_CHECK(a.blocks.back().info() == Eigen::Success, "a diagonal block of H + λI is not positive definite");
      }
      team->Count(robot(r), (local(r) / 6) * (72 + 36));
    }
  }
  auto apply = [&](std::size_t r) {  // z = M⁻¹g
    Agent& a = agents[r];
    a.z.resize(a.g.size());
    for (std::size_t b = 0; b < a.blocks.size(); ++b)
      a.z.segment<6>(6 * static_cast<long>(b)) = a.blocks[b].solve(Vec6(a.g.segment<6>(6 * static_cast<long>(b))));
    team->Count(robot(r), 72 * static_cast<long>(a.blocks.size()));
  };

  const double ee = reduce([&](std::size_t r) { return Dot(agents[r].share->e, agents[r].share->e); });
  const int max_iterations = options.max_iterations > 0 ? options.max_iterations : 10 * n;
  DcgResult result;
  double gg_prev = 1;
  for (int m = 0;; ++m) {
    // Step 1: g_m = (H + λI) δx_m − e, each robot its rows.
    for (std::size_t r = 0; r < agents.size(); ++r) {
      Agent& a = agents[r];
      a.g = a.share->H * a.dx - a.share->e;
      for (long j = 0; j < local(r); ++j) a.g[j] += lambda * a.dx[a.share->rows[j]];
      team->Count(robot(r), 2 * nnz(r) + 3 * local(r));
    }
    // Step 2: g_mᵀg_m (and g_mᵀz_m) to the root, which decides β_m and whether to stop, and
    // broadcasts both.
    double gg = 0, gz = 0;
    if (precondition) {
      std::vector<std::vector<double>> partial(agents.size());
      for (std::size_t r = 0; r < agents.size(); ++r) {
        apply(r);
        partial[r] = {Dot(agents[r].g, agents[r].g), Dot(agents[r].g, agents[r].z)};
        team->Count(robot(r), 4 * local(r));
      }
      const std::vector<double> sums = team->TreeSum(std::move(partial), false);
      gg = sums[0], gz = sums[1];
    } else {
      gg = gz = reduce([&](std::size_t r) { return Dot(agents[r].g, agents[r].g); });
    }
    const bool converged = std::sqrt(gg) <= options.tolerance * std::sqrt(ee);
    const double beta = m == 0 ? 0 : gz / gg_prev;
    team->Count(team->Root(), 1);
    const std::vector<double> decision = team->BroadcastFromRoot({beta, converged ? 1.0 : 0.0});
    MRLOC_CHECK(N == 1 || decision.size() == 2, "a lost broadcast");
    result.relative_residual = ee > 0 ? std::sqrt(gg / ee) : 0;
    if (converged) break;
    gg_prev = gz;
    // Step 3: s_m = −z_m + β_m s_{m−1} (z_m = g_m without preconditioning).
    for (std::size_t r = 0; r < agents.size(); ++r) {
      agents[r].s = -(precondition ? agents[r].z : agents[r].g) + beta * agents[r].s;
      team->Count(robot(r), 2 * local(r));
    }
    // Step 4a: s_mᵀg_m to the root.
    const double sg = reduce([&](std::size_t r) { return Dot(agents[r].s, agents[r].g); });
    // Step 4b: every robot broadcasts its rows of s_m; then h_m = (H + λI) s_m and s_mᵀh_m.
    for (std::size_t r = 0; r < agents.size(); ++r) {
      const Eigen::VectorXd& s = agents[r].s;
      team->channel().Broadcast({robot(r), 0, std::vector<double>(s.data(), s.data() + s.size())}, team->robots());
    }
    for (std::size_t r = 0; r < agents.size(); ++r) {
      Agent& a = agents[r];
      for (long j = 0; j < local(r); ++j) a.s_full[a.share->rows[j]] = a.s[j];
      for (const TeamMessage& msg : team->channel().Receive(robot(r))) {
        const Agent& from = agents[static_cast<std::size_t>(team->Rank(msg.from))];
        MRLOC_CHECK(msg.values.size() == from.share->rows.size(), "a direction broadcast of the wrong size");
        for (std::size_t j = 0; j < msg.values.size(); ++j) a.s_full[from.share->rows[j]] = msg.values[j];
      }
    }
    std::vector<Eigen::VectorXd> h(agents.size());
    for (std::size_t r = 0; r < agents.size(); ++r) {
      Agent& a = agents[r];
      h[r] = a.share->H * a.s_full + lambda * a.s;
      team->Count(robot(r), 2 * nnz(r) + 2 * local(r));
    }
    const double sh = reduce([&](std::size_t r) { return Dot(agents[r].s, h[r]); });
    // Step 4c: γ_m at the root, broadcast.
    MRLOC_CHECK(sh > 0, "H + λI not positive definite along the CG direction (sᵀHs = " << sh << ")");
    const double gamma = -sg / sh;
    team->Count(team->Root(), 1);
    const std::vector<double> gamma_in = team->BroadcastFromRoot({gamma});
    MRLOC_CHECK(N == 1 || gamma_in.size() == 1, "a lost broadcast");
    // Step 5: δx_{m+1} = δx_m + γ_m s_m, every robot the whole vector.
    for (std::size_t r = 0; r < agents.size(); ++r) {
      agents[r].dx += gamma * agents[r].s_full;
      team->Count(robot(r), 2L * n);
    }
    result.iterations = m + 1;
    if (result.iterations >= max_iterations) {
      // The residual of the returned iterate is not known without another step 1; report ‖g_m‖.
      break;
    }
  }
  result.dx = agents[0].dx;
  return result;
}

}  // namespace mrloc
