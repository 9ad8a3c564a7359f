#include "estimate/graph/chordal.h"

#include <Eigen/Sparse>
#include <Eigen/SVD>

#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {
namespace {

struct Pose {
  int u, v;  // variable indices, -1 for the grounded node (the identity)
  SE3 T_uv;
  double kappa, tau;
};

// The nearest rotation to M in the Frobenius norm: U·diag(1, 1, det(UVᵀ))·Vᵀ.
Mat3 ProjectToSo3(const Mat3& M) {
  const Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

// Solves H x = b, H the 3n-square normal matrix of edges whose residual is x_v − B x_u − c, with
// weight w (the grounded end's x is known and in c). Each edge adds w·[I, −B; −Bᵀ, BᵀB].
Eigen::MatrixXd SolveNormal(int n, const std::vector<Pose>& edges, const std::vector<Mat3>& B, const std::vector<double>& w,
                            const Eigen::MatrixXd& c, const Eigen::MatrixXd& known_u, const Eigen::MatrixXd& known_v) {
  std::vector<Eigen::Triplet<double>> t;
  const long cols = c.cols();
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(3 * n, cols);
  const auto block = [&](int r, int col, const Mat3& M) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t.emplace_back(3 * r + i, 3 * col + j, M(i, j));
  };
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const int u = edges[e].u, v = edges[e].v;
    const Mat3& Be = B[e];
    // residual r = x_v − Be x_u − c_e; with a known end its value moves into the constant.
    Eigen::MatrixXd ce = c.middleRows(3 * static_cast<long>(e), 3);
    if (u < 0) ce += Be * known_u.middleRows(3 * static_cast<long>(e), 3);
    if (v < 0) ce -= known_v.middleRows(3 * static_cast<long>(e), 3);
    if (v >= 0) {
      block(v, v, w[e] * Mat3::Identity());
      b.middleRows(3 * v, 3) += w[e] * ce;
    }
    if (u >= 0) {
      block(u, u, w[e] * Be.transpose() * Be);
      b.middleRows(3 * u, 3) -= w[e] * Be.transpose() * ce;
    }
    if (u >= 0 && v >= 0) {
      block(v, u, -w[e] * Be);
      block(u, v, -w[e] * Be.transpose());
    }
  }
  Eigen::SparseMatrix<double> H(3 * n, 3 * n);
  H.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
  if (ldlt.info() != Eigen::Success) throw InputError("chordal initialization: a node has no path of pose edges to a known pose");
  Eigen::MatrixXd x = ldlt.solve(b);
  if (ldlt.info() != Eigen::Success || !x.allFinite() || (ldlt.vectorD().array() <= 1e-14 * ldlt.vectorD().cwiseAbs().maxCoeff()).any())
    throw InputError("chordal initialization: a node has no path of pose edges to a known pose");
  return x;
}

}  // namespace

ChordalWeights ChordalWeightsOf(const Edge& e, const CostOptions& options) {
  if (options.weighting != Weighting::kCovariance) return {};
  const Covariance S = WeightingCovariance(e, options);
  return {3 / (2 * S.bottomRightCorner(3, 3).trace()), 3 / S.topLeftCorner(3, 3).trace()};
}

const PoseMeasurement& PoseEdgeOf(const Edge& e, std::string_view who) {
  const auto* z = std::get_if<PoseMeasurement>(&e.z);
  if (!z || e.kind == EdgeKind::kLandmark)
    throw InputError(std::string(who) + " covers pose edges only; robot " + std::to_string(e.from.robot) +
                     " at step " + std::to_string(e.from.k) + " has a " + std::string(ToString(TypeOf(e.z))) + " " +
                     std::string(ToString(e.kind)) + " edge");
  return *z;
}

std::vector<SE3> ChordalValues(const MeasurementGraph& graph, const CostOptions& options) {
  // Variables: every node but the grounded one, in node order.
  std::vector<int> var(graph.nodes().size(), -1);
  int n = 0;
  for (std::size_t i = 0; i < graph.nodes().size(); ++i)
    if (graph.nodes()[i].robot != 0) var[i] = n++;
  std::vector<Pose> edges;
  for (const Edge& e : graph.edges()) {
    const PoseMeasurement& z = PoseEdgeOf(e, "chordal initialization");
    const ChordalWeights w = ChordalWeightsOf(e, options);
    edges.push_back({var[static_cast<std::size_t>(graph.IndexOf(e.from))], var[static_cast<std::size_t>(graph.IndexOf(e.to))],
                     z.T_ij, w.kappa, w.tau});
  }
  std::vector<SE3> out(graph.nodes().size());
  if (n == 0) return out;
  const long m = static_cast<long>(edges.size());
  // Rotations: row r of R_v is x_v; R_v − R_u R̃ row-wise is x_v − R̃ᵀ x_u, three right-hand sides.
  std::vector<Mat3> B(edges.size());
  std::vector<double> w(edges.size());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * m, 3), known = Eigen::MatrixXd::Zero(3 * m, 3);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    B[e] = edges[e].T_uv.rotation().matrix().transpose();
    w[e] = edges[e].kappa;
    known.middleRows(3 * static_cast<long>(e), 3) = Mat3::Identity();  // the grounded node's rows, as columns
  }
  const Eigen::MatrixXd X = SolveNormal(n, edges, B, w, c, known, known);
  std::vector<Mat3> R(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) R[static_cast<std::size_t>(v)] = ProjectToSo3(X.middleRows(3 * v, 3).transpose());
  // Translations: t_v − t_u − R_u t̃ with R_u fixed; the grounded node's t is 0.
  for (std::size_t e = 0; e < edges.size(); ++e) {
    B[e] = Mat3::Identity();
    w[e] = edges[e].tau;
    const Mat3 Ru = edges[e].u < 0 ? Mat3::Identity() : R[static_cast<std::size_t>(edges[e].u)];
    c.middleRows(3 * static_cast<long>(e), 3).col(0) = Ru * edges[e].T_uv.translation();
  }
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(3 * m, 1);
  const Eigen::MatrixXd t = SolveNormal(n, edges, B, w, c.leftCols(1), zero, zero);
  for (std::size_t i = 0; i < graph.nodes().size(); ++i)
    if (var[i] >= 0) out[i] = SE3(SO3::FromMatrix(R[static_cast<std::size_t>(var[i])]), t.middleRows(3 * var[i], 3));
  return out;
}

}  // namespace mrloc
