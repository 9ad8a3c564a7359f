#include "estimate/common/chi_square.h"

#include <cmath>

#include "estimate/common/check.h"

namespace mrloc {

// P(a, x), the regularized lower incomplete gamma function: its series for x < a + 1, else 1 −
// the continued fraction of Q (Press et al., Numerical Recipes, 3rd ed., Sec. 6.2).
double RegularizedGammaP(double a, double x) {
  if (x <= 0) return 0;
  const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1) {
    double sum = 1 / a, term = sum;
    for (int n = 1; n < 10000 && std::abs(term) > std::abs(sum) * 1e-16; ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return sum * std::exp(log_prefix);
  }
  // Lentz's method for Q's continued fraction.
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return 1 - std::exp(log_prefix) * h;
}


double ChiSquareQuantile(double p, double dof) {
  MRLOC_CHECK(p > 0 && p < 1 && dof > 0, "χ² quantile p " << p << ", dof " << dof);
  double lo = 0, hi = dof + 10 * std::sqrt(2 * dof) + 10;
  while (RegularizedGammaP(dof / 2, hi / 2) < p) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (RegularizedGammaP(dof / 2, mid / 2) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

bool ChiSquarePasses(double d2, double dof, double p) {
  MRLOC_CHECK(p > 0 && p < 1 && dof > 0, "χ² test p " << p << ", dof " << dof);
  return RegularizedGammaP(dof / 2, d2 / 2) <= p;
}

}  // namespace mrloc
