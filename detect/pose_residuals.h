// Internal to detect/: the whitened reprojection residuals of tags for pose refinement, over any
// parameterisation with M parameters (6 for T_cam_x, 3 for a planar pose).
//
// A refined tag (TagObservation::refined) contributes one residual per edge sample: its signed
// distance, in image pixels, from the projected tag edge. Edge samples have independent noise
// along the edge normal, so Σ = σ̂² (AᵀA)⁻¹ with σ̂² = RSS/(N − M) is a consistent covariance
// (tests/detect/test_target_pose.cpp). An unrefined tag contributes its 4 corners (2 residuals
// each, whitened by J_ideal_px⁻¹), with σ_c from the options.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "detect/corners.h"
#include "detect/undistort.h"

namespace mrloc::detail {

// One tag in a refinement: its observation and where its corners are (corner k in frame x).
struct TagCornersX {
  const TagObservation* obs;
  std::array<Vec3, 4> corners_x;
};

inline std::array<Vec3, 4> SquareCorners(double s) {
  return {Vec3(-s / 2, s / 2, 0), Vec3(s / 2, s / 2, 0), Vec3(s / 2, -s / 2, 0), Vec3(-s / 2, -s / 2, 0)};
}

template <int M>
struct Linearisation {
  using MatM = Eigen::Matrix<double, M, M>;
  using VecM = Eigen::Matrix<double, M, 1>;
  double edge_cost = 0;    // Σ r² of edge residuals (image px²)
  double corner_cost = 0;  // Σ ‖r‖² of corner residuals
  int edge_n = 0;          // edge residuals
  int corner_n = 0;        // corner points (2 residuals each)
  MatM H_edge = MatM::Zero(), H_corner = MatM::Zero();
  VecM g_edge = VecM::Zero(), g_corner = VecM::Zero();
  bool valid = true;
  double cost() const { return edge_cost + corner_cost; }
  MatM H() const { return H_edge + H_corner; }
  VecM g() const { return g_edge + g_corner; }
  // RMS distance of edge samples (refined tags) or corners, image pixels.
  double rms_px() const {
    if (edge_n > 0) return std::sqrt(edge_cost / edge_n);
    return corner_n > 0 ? std::sqrt(corner_cost / corner_n) : 0.0;
  }
};

// point(p_x, &p_cam, &J) gives the camera-frame point and d p_cam / d params (3×M).
template <int M, class PointFn>
Linearisation<M> Linearise(const std::vector<TagCornersX>& tags, const Undistorter& und, PointFn point,
                           bool jacobian) {
  using Row = Eigen::Matrix<double, 1, M>;
  using J3 = Eigen::Matrix<double, 3, M>;
  Linearisation<M> L;
  for (const TagCornersX& t : tags) {
    std::array<Eigen::Vector2d, 4> uv;
    std::array<Eigen::Matrix<double, 2, M>, 4> Juv;
    for (int k = 0; k < 4; ++k) {
      Vec3 pc;
      J3 J;
      point(t.corners_x[k], &pc, &J);
      if (!(pc.z() > 1e-9)) { L.valid = false; return L; }
      Eigen::Matrix<double, 2, 3> Jp;
      uv[k] = und.ProjectIdeal(pc, &Jp);
      Juv[k] = Jp * J;
    }
    if (t.obs->refined) {
      for (int k = 0; k < 4; ++k) {
        const auto& a = uv[k];
        const auto& b = uv[(k + 1) % 4];
        const Eigen::Vector2d d = b - a;
        const double len = d.norm();
        if (!(len > 1e-9)) { L.valid = false; return L; }
        const Eigen::Vector2d dp(-d.y(), d.x());
        const double w = t.obs->edges[k].whitening;
        for (const Eigen::Vector2d& q : t.obs->edges[k].ideal) {
          const Eigen::Vector2d qa = q - a;
          const double f = dp.dot(qa);
          const double r = w * f / len;
          L.edge_cost += r * r;
          ++L.edge_n;
          if (jacobian) {
            const Eigen::Vector2d df_dd(qa.y(), -qa.x());
            const Eigen::Vector2d dr_dd = df_dd / len - f * d / (len * len * len);
            const Eigen::Vector2d dr_da = -dp / len - dr_dd;
            const Row A = w * (dr_da.transpose() * Juv[k] + dr_dd.transpose() * Juv[(k + 1) % 4]);
            L.H_edge += A.transpose() * A;
            L.g_edge += A.transpose() * r;
          }
        }
      }
    } else {
      for (int k = 0; k < 4; ++k) {
        const Eigen::Matrix2d W = t.obs->J_ideal_px[k].inverse();
        const Eigen::Vector2d r = W * (uv[k] - t.obs->ideal[k]);
        L.corner_cost += r.squaredNorm();
        ++L.corner_n;
        if (jacobian) {
          const Eigen::Matrix<double, 2, M> A = W * Juv[k];
          L.H_corner += A.transpose() * A;
          L.g_corner += A.transpose() * r;
        }
      }
    }
  }
  return L;
}

// Levenberg–Marquardt over a parameter state with retraction `plus(state, step)`.
template <int M, class State, class LinFn, class PlusFn>
State MinimiseLm(State s, LinFn lin, PlusFn plus, int max_iterations, Linearisation<M>* final_lin, int* iterations) {
  Linearisation<M> L = lin(s, true);
  if (!L.valid) { *final_lin = L; return s; }
  double lambda = 1e-6;
  int it = 0;
  for (; it < max_iterations; ++it) {
    bool improved = false, converged = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      Eigen::Matrix<double, M, M> A = L.H();
      A.diagonal() += lambda * L.H().diagonal().cwiseMax(1e-12);
      const Eigen::Matrix<double, M, 1> step = A.ldlt().solve(-L.g());
      const State sn = plus(s, step);
      const Linearisation<M> Ln = lin(sn, false);
      if (Ln.valid && Ln.cost() <= L.cost()) {
        converged = step.norm() < 1e-12 || L.cost() - Ln.cost() <= 1e-14 * std::max(1e-6, Ln.cost());
        s = sn;
        L = lin(s, true);
        lambda = std::max(lambda / 4, 1e-12);
        improved = true;
      } else {
        lambda *= 8;
      }
    }
    if (!improved || converged) break;
  }
  *final_lin = L;
  if (iterations) *iterations = it + 1;
  return s;
}

// σ² (AᵀA)⁻¹ with edge residuals' σ̂² = RSS/(N − M) when there are enough of them, and σ_c for
// corner residuals.
template <int M>
Eigen::Matrix<double, M, M> Covariance(const Linearisation<M>& L, double corner_sigma_px, double min_edge_sigma_px) {
  using MatM = Eigen::Matrix<double, M, M>;
  double s2 = corner_sigma_px * corner_sigma_px;
  MatM info = L.H_corner / s2;
  if (L.edge_n > 0) {
    const int dof = std::max(1, L.edge_n - (L.corner_n > 0 ? 0 : M));
    const double se2 = std::max(L.edge_cost / dof, min_edge_sigma_px * min_edge_sigma_px);
    info += L.H_edge / se2;
  }
  return info.ldlt().solve(MatM::Identity());
}

}  // namespace mrloc::detail
