#pragma once

// Quantiles of the χ² distribution for both back-ends' gates and eval's NEES bands (no such
// function in the standard library or the project's dependencies): the x with
// P(χ²_k ≤ x) = p, by bisection on the regularized lower incomplete gamma function
// P(k/2, x/2) (series expansion, Numerical Recipes §6.2). Exact to 1e-10 relative, for
// k ≥ 1 and 0 < p < 1.
namespace sirvio {

double chi2Cdf(int dof, double x);
double chi2Quantile(int dof, double p);

}  // namespace sirvio
