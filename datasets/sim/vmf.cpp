#include "datasets/sim/vmf.h"

#include <algorithm>
#include <cmath>

#include "datasets/sim/draw.h"
#include "estimate/common/check.h"

namespace mrloc {

Eigen::Quaterniond SampleVmfQuaternion(double kappa, std::mt19937_64& rng) {
  MRLOC_CHECK(kappa > 0 && std::isfinite(kappa), "VMF concentration " << kappa);
  constexpr double p = 4;  // S³ ⊂ R⁴
  // Wood (1994), step 0; b in the form without cancellation for large κ.
  const double b = (p - 1) / (2 * kappa + std::sqrt(4 * kappa * kappa + (p - 1) * (p - 1)));
  const double x0 = (1 - b) / (1 + b);
  const double c = kappa * x0 + (p - 1) * std::log(1 - x0 * x0);
  std::gamma_distribution<double> gamma((p - 1) / 2, 1.0);
  std::uniform_real_distribution<double> uniform(0, 1);
  double w = 0;
  while (true) {
    const double g1 = gamma(rng), g2 = gamma(rng);
    const double z = g1 / (g1 + g2);  // Beta((p−1)/2, (p−1)/2)
    w = (1 - (1 + b) * z) / (1 - (1 - b) * z);
    const double u = uniform(rng);
    if (kappa * w + (p - 1) * std::log(1 - x0 * w) - c >= std::log(u)) break;
  }
  // A uniform direction on S² for the vector part.
  std::normal_distribution<double> n(0, 1);
  Vec3 v;
  do {
    v = Draw3(n, rng);
  } while (v.norm() < 1e-12);
  v.normalize();
  const double s = std::sqrt(std::max(0.0, 1 - w * w));
  return Eigen::Quaterniond(w, s * v.x(), s * v.y(), s * v.z());
}

SO3 SampleVmfRotation(double kappa, std::mt19937_64& rng) {
  return SO3::FromQuaternion(SampleVmfQuaternion(kappa, rng));
}

double VmfMeanResultantLength(double kappa) {
  // I₂/I₁ overflows for large κ; use the asymptotic ratio there (error < 1e-12 for κ > 500).
  if (kappa > 500) {
    const double k = kappa;
    // I_ν(κ) ~ e^κ/√(2πκ) (1 − (4ν²−1)/(8κ) + (4ν²−1)(4ν²−9)/(2(8κ)²) − ...)
    auto series = [k](double nu) {
      const double m = 4 * nu * nu;
      double term = 1, sum = 1;
      for (int j = 1; j < 12; ++j) {
        term *= -(m - (2 * j - 1) * (2 * j - 1)) / (j * 8 * k);
        sum += term;
      }
      return sum;
    };
    return series(2) / series(1);
  }
  return std::cyl_bessel_i(2.0, kappa) / std::cyl_bessel_i(1.0, kappa);
}

double VmfTangentVariance(double kappa) {
  MRLOC_CHECK(kappa > 0 && std::isfinite(kappa), "VMF concentration " << kappa);
  // The mass lies within a few 1/√κ of ψ = 0 (and of π for small κ): integrate where it is.
  const double upper = std::min(M_PI, 60 / std::sqrt(kappa));
  const int n = 20000;  // even
  const double h = upper / n;
  double mass = 0, moment = 0;
  for (int i = 0; i <= n; ++i) {
    const double psi = i * h;
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    const double density = std::exp(kappa * (std::cos(psi) - 1)) * std::sin(psi) * std::sin(psi);
    const double angle = 2 * std::min(psi, M_PI - psi);
    mass += w * density;
    moment += w * density * angle * angle;
  }
  return moment / mass / 3;
}

}  // namespace mrloc
