// Von Mises–Fisher noise on unit quaternions (Mardia & Jupp 2000), as in Knuth & Barooah Sec. 6:
// density ∝ exp(κ μᵀq) on S³, here with mean μ = the identity quaternion. Sampled exactly with
// Wood's rejection algorithm (Wood 1994, "Simulation of the von Mises Fisher distribution",
// Comm. Statist. Simulation Comput. 23(1)), which needs no approximation for any κ > 0.
//
// For large κ the rotation vector of the sample is close to N(0, (4/κ)·I₃): about 2/√κ rad per
// axis (0.02 rad at κ = 10⁴, 0.2 rad at κ = 100).
#pragma once

#include <random>

#include "estimate/lie/so3.h"

namespace mrloc {

// A unit quaternion (qw ≥ 0 not enforced) drawn from VMF(identity, κ) on S³; κ > 0 (CHECK).
Eigen::Quaterniond SampleVmfQuaternion(double kappa, std::mt19937_64& rng);

// The rotation of SampleVmfQuaternion.
SO3 SampleVmfRotation(double kappa, std::mt19937_64& rng);

// E[qw] under VMF(identity, κ) on S³: the mean resultant length A₄(κ) = I₂(κ)/I₁(κ).
double VmfMeanResultantLength(double kappa);

// The per-axis variance E[φφᵀ]/I of the rotation vector φ = Log(q) of a VMF(identity, κ) sample:
// E‖φ‖²/3, by Simpson quadrature of the density of the half angle ψ of q, ∝ e^{κ cos ψ} sin²ψ on
// [0, π], with ‖φ‖ = 2·min(ψ, π − ψ) (q and −q are one rotation). ≈ 4/κ for large κ. This is the
// simulator's covariance of VMF rotation noise (isotropic, so exact up to the quadrature).
double VmfTangentVariance(double kappa);

}  // namespace mrloc
