// g2o pose graphs (docs/formats.md §10): reading 2-D and 3-D files into plain data, turning one
// into a measurement set the centralized solvers run on, and writing a set's graph G(K).
// The information matrix is read and written as the field's tools do (the Ceres pose_graph_3d
// example, GTSAM's readG2o, SE-Sync): in g2o's order x y z, then the three rotation axes, as the
// information of the translation and of the rotation angle, i.e. of mrloc's ξ = [ρ; φ] in
// T·Exp(ξ) (g2o's own EdgeSE3 applies it to the quaternion's vector part, ≈ φ/2).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

struct G2oVertex {
  long id = 0;
  SE3 T_0v;       // the vertex's value (VERTEX_SE3:QUAT id x y z qx qy qz qw, or VERTEX_SE2 id x y θ)
  long line = 0;  // its line in the file
};
struct G2oEdge {
  long from = 0;
  long to = 0;
  SE3 T_from_to;            // the measured pose of `to` in `from`'s frame
  Mat6 information;         // of ξ = [ρ; φ], mrloc's axis order x y z rx ry rz
  long line = 0;
};
struct G2oGraph {
  int dim = 3;                        // 2: VERTEX_SE2/EDGE_SE2; 3: VERTEX_SE3:QUAT/EDGE_SE3:QUAT
  std::vector<G2oVertex> vertices;    // file order; ids unique, in any order, not necessarily contiguous
  std::vector<G2oEdge> edges;         // file order; both ends are vertices of the file
  std::vector<long> fixed;            // FIX lines' ids
  std::map<std::string, long> other;  // lines with any other tag (landmarks, parameters, ...): tag → count
};

// How a 2-D file's edges are lifted to 3-D: the out-of-plane axes z, roll and pitch are measured
// as 0 with this standard deviation (m, rad).
struct G2oReadOptions {
  double planar_sigma = 1e-3;
};

// Reads a g2o file. A file holds 2-D or 3-D poses, not both. Every malformed line (a missing or
// extra number, a number that is not finite, a quaternion whose norm is off 1 by more than 1e-5
// (g2o prints 6 significant digits), an information matrix that is not symmetric positive
// definite within formats.md §2.1's limits, an edge to an unknown vertex or to itself, a repeated
// vertex id) is an InputError at FILE:LINE.
G2oGraph ReadG2o(const std::filesystem::path& file, const G2oReadOptions& options = {});

// The measurement set of a g2o graph: every vertex is a robot at k = 0 (robots 1..n in ascending
// vertex id), every edge a pose row of inter_robot.csv with covariance information⁻¹. The file's
// vertex values are the initial poses: the anchors (the FIX ids, else the first vertex of the
// file) with standard deviation anchor_sigma, every other vertex with free_sigma, so that weighted
// solvers (weighting: covariance) are pulled to the file's values only negligibly.
struct G2oImportOptions {
  double anchor_sigma = 1e-6;  // m, rad: the prior of an anchor (formats.md's known_prior_sigma)
  double free_sigma = 1e6;     // m, rad: the prior of every other vertex, around its value in the file
};
struct G2oImport {
  MeasurementSet set;
  std::vector<long> ids;       // robot r is vertex ids[r - 1]
  std::vector<long> anchors;   // the anchored vertex ids
};
G2oImport G2oToMeasurementSet(const G2oGraph& graph, const G2oImportOptions& options = {});

// The graph G(K) of a measurement set as a 3-D g2o file: a vertex per node (robot, k), with id
// k·r + (the robot's rank among the r robots, from 0) and its dead-reckoned value; a FIX per
// robot's k = 0 node (Assumption 1); an EDGE_SE3:QUAT per inter-time row and per pose row of
// inter_robot.csv, with information cov⁻¹, or the identity for a row without covariance (the
// papers' unit weights). Other rows have no g2o edge: they are counted in `skipped` by file and
// type, never dropped silently.
struct G2oExport {
  std::string text;
  std::string ids_csv;                 // "id,k,robot" per vertex
  long vertices = 0;
  long edges = 0;
  std::map<std::string, long> skipped;  // "inter_robot bearing", "inter_landmark distance", ... → rows
  bool prior_covariance_dropped = false;  // initial.csv had covariances, which FIX does not carry
};
G2oExport FormatG2o(const MeasurementSet& set);

}  // namespace mrloc
