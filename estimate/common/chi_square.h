// The χ² distribution's quantiles, for the NEES bounds (evaluate/consistency.h) and the outlier
// gates and robust thresholds (estimate/graph/robust.h).
#pragma once

namespace mrloc {

// The p-quantile (0 < p < 1) of χ² with `dof` > 0 degrees of freedom: the inverse of the
// regularized lower incomplete gamma P(dof/2, x/2), by bisection to 1e-12 relative.
double ChiSquareQuantile(double p, double dof);

// Whether d² ≤ χ²_dof(p), by the CDF at d² (one evaluation of P, not the quantile's bisection).
bool ChiSquarePasses(double d2, double dof, double p);

// P(a, x), the regularized lower incomplete gamma function (the χ² CDF is P(dof/2, x/2)).
double RegularizedGammaP(double a, double x);

}  // namespace mrloc
