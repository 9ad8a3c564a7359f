#include "estimate/estimators/mrpt.h"

#include <mrpt/graphs/CNetworkOfPoses.h>
#include <mrpt/graphslam/levmarq.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPose3DPDFGaussianInf.h>

#include "estimate/common/check.h"
#include "estimate/common/error.h"

namespace mrloc {

namespace {

mrpt::poses::CPose3D ToMrpt(const SE3& T) {
  mrpt::math::CMatrixDouble44 M;
  M.setIdentity();
  const Mat3 R = T.rotation().matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M(r, c) = R(r, c);
    M(r, 3) = T.translation()[r];
  }
  return mrpt::poses::CPose3D(M);
}

SE3 FromMrpt(const mrpt::poses::CPose3D& P) {
  mrpt::math::CMatrixDouble44 M;
  P.getHomogeneousMatrix(M);
  Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = M(r, c);
  return SE3(SO3::FromMatrix(R), Vec3(M(0, 3), M(1, 3), M(2, 3)));
}

}  // namespace

void MrptOptions::Validate() const {
  if (max_iterations < 1) throw UsageError("mrpt: max_iterations must be >= 1");
  if (!(e1 > 0) || !(e2 > 0)) throw UsageError("mrpt: e1 and e2 must be > 0");
  if (!(known_prior_sigma > 0)) throw UsageError("mrpt: known_prior_sigma must be > 0");
}

SolveSummary SolveGraphWithMrpt(const MeasurementGraph& graph, std::vector<SE3>* values, const MrptOptions& o) {
  MRLOC_CHECK(values->size() == graph.nodes().size(), "values not aligned with the graph");
  mrpt::graphs::CNetworkOfPoses3DInf g;
  for (std::size_t u = 0; u < graph.nodes().size(); ++u) {
    MRLOC_CHECK(graph.nodes()[u].robot != 0 || u == 0, "the grounded node must be node 0");
    g.nodes[u] = ToMrpt((*values)[u]);
  }
  g.root = 0;
  CostOptions co;
  co.weighting = o.weighting;
  co.known_prior_sigma = o.known_prior_sigma;
  for (const Edge& e : graph.edges()) {
    const auto* z = std::get_if<PoseMeasurement>(&e.z);
    if (!z || e.kind == EdgeKind::kLandmark)
      throw InputError("mrpt takes pose measurements only, but the " + std::string(ToString(e.kind)) + " row of robot " +
                       std::to_string(e.from.robot) + " at step " + std::to_string(e.from.k) + " is a " +
                       std::string(ToString(TypeOf(e.z))) + " (use rpgo or epgo)");
    mrpt::math::CMatrixDouble66 info;
    info.setIdentity();
    if (o.weighting == Weighting::kCovariance) {
      const Mat6 I = Mat6(WeightingCovariance(e, co)).inverse();  // in MRPT's order x, y, z, rx, ry, rz
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) info(r, c) = I(r, c);
    }
    g.insertEdge(static_cast<mrpt::graphs::TNodeID>(graph.IndexOf(e.from)),
                 static_cast<mrpt::graphs::TNodeID>(graph.IndexOf(e.to)),
                 mrpt::poses::CPose3DPDFGaussianInf(ToMrpt(z->T_ij), info));
  }
  SolveSummary s;
  // rpgo's cost of the same graph (mrpt.h: MRPT's, halved), before and after; variable u − 1 is node u.
  const GraphCost cost = BuildCost(graph, co);
  const double before = cost.cost.Cost(std::vector<SE3>(values->begin() + 1, values->end()));
  mrpt::graphslam::TResultInfoSpaLevMarq info;
  mrpt::containers::yaml params = mrpt::containers::yaml::Map();
  params["max_iterations"] = static_cast<uint64_t>(o.max_iterations);
  params["e1"] = o.e1;
  params["e2"] = o.e2;
  mrpt::graphslam::optimize_graph_spa_levmarq(g, info, nullptr, params);
  for (std::size_t u = 1; u < graph.nodes().size(); ++u) (*values)[u] = FromMrpt(g.nodes.at(u));
  s.initial_cost = before;
  s.final_cost = cost.cost.Cost(std::vector<SE3>(values->begin() + 1, values->end()));
  s.iterations = static_cast<int>(info.num_iters);
  s.termination = static_cast<int>(info.num_iters) >= o.max_iterations ? Termination::kMaxIterations
                                                                         : Termination::kGradientTolerance;
  return s;
}

Mrpt::Mrpt(MrptOptions options) : options_(std::move(options)) { options_.Validate(); }

void Mrpt::Reset(const Priors& priors) {
  initial_ = priors.T_0i;
  initial_cov_ = priors.cov;
  graph_ = MeasurementGraph();
  values_.clear();
}

StepOutput Mrpt::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == graph_.step() + 1, "step " << in.k << " out of order");
  const auto odometry = OdometryOf(in, initial_);
  std::map<int, SE3> warm;
  for (const auto& [robot, T] : initial_)
    warm[robot] = in.k == 0 ? T : values_[graph_.IndexOf({robot, in.k - 1})] * *odometry.at(robot);
  const std::size_t old_nodes = graph_.nodes().size();
  GrowGraph(initial_, in.rows, &graph_, initial_cov_);
  values_.resize(graph_.nodes().size());
  for (std::size_t u = old_nodes; u < graph_.nodes().size(); ++u) {
    const PoseId id = graph_.nodes()[u];
    values_[u] = id.robot == 0 ? SE3::Identity() : warm.at(id.robot);
  }
  StepOutput out;
  out.solves.push_back(SolveGraphWithMrpt(graph_, &values_, options_));
  for (const auto& [robot, T] : initial_) out.T_0i[robot] = values_[graph_.IndexOf({robot, in.k})];
  return out;
}

}  // namespace mrloc
