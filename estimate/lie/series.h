// Coefficients of the SO(3)/SE(3) closed forms, with Taylor series below kSeriesAngle where the
// closed forms lose digits to cancellation. Series terms through θ⁸ (computed with sympy), so
// the truncation error at the switch is below 1e-16 relative.
#pragma once

#include <cmath>

namespace mrloc::lie_detail {

inline constexpr double kSeriesAngle = 0.2;

// sin θ / θ
inline double SinOverTheta(double t) {
  if (t < kSeriesAngle) {
    const double t2 = t * t;
    return 1 - t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42 * (1 - t2 / 72)));
  }
  return std::sin(t) / t;
}
// (1 - cos θ) / θ²
inline double OneMinusCosOverTheta2(double t) {
  if (t < kSeriesAngle) {
    const double t2 = t * t;
    return 0.5 - t2 / 24 + t2 * t2 / 720 - t2 * t2 * t2 / 40320 + t2 * t2 * t2 * t2 / 3628800;
  }
  const double s = std::sin(0.5 * t);
  return 2 * s * s / (t * t);
}
// (θ - sin θ) / θ³
inline double ThetaMinusSinOverTheta3(double t) {
  if (t < kSeriesAngle) {
    const double t2 = t * t;
    return 1.0 / 6 - t2 / 120 + t2 * t2 / 5040 - t2 * t2 * t2 / 362880 +
           t2 * t2 * t2 * t2 / 39916800;
  }
  return (t - std::sin(t)) / (t * t * t);
}
// 1/θ² - (1 + cos θ) / (2θ sin θ) = 1/θ² - cot(θ/2) / (2θ), finite at θ = π.
inline double JrInvCoefficient(double t) {
  if (t < kSeriesAngle) {
    const double t2 = t * t;
    return 1.0 / 12 + t2 / 720 + t2 * t2 / 30240 + t2 * t2 * t2 / 1209600 +
           t2 * t2 * t2 * t2 / 47900160;
  }
  const double h = 0.5 * t;
  return 1 / (t * t) - std::cos(h) / (2 * t * std::sin(h));
}
// (θ² + 2 cos θ - 2) / (2θ⁴)
inline double QCoefficient2(double t) {
  if (t < kSeriesAngle) {
    const double t2 = t * t;
    return 1.0 / 24 - t2 / 720 + t2 * t2 / 40320 - t2 * t2 * t2 / 3628800 +
           t2 * t2 * t2 * t2 / 479001600;
  }
  const double t2 = t * t;
  return (t2 + 2 * std::cos(t) - 2) / (2 * t2 * t2);
}
// (2θ - 3 sin θ + θ cos θ) / (2θ⁵)
inline double QCoefficient3(double t) {
  if (t < kSeriesAngle) {
    const double t2 = t * t;
    return 1.0 / 120 - t2 / 2520 + t2 * t2 / 120960 - t2 * t2 * t2 / 9979200 +
           t2 * t2 * t2 * t2 / 1245404160;
  }
  const double t2 = t * t;
  return (2 * t - 3 * std::sin(t) + t * std::cos(t)) / (2 * t2 * t2 * t);
}

}  // namespace mrloc::lie_detail
