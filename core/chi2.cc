#include "core/chi2.h"

#include <cassert>
#include <cmath>

namespace sirvio {

namespace {

// P(a, x) by its series (converges for any x; slowly for x ≫ a, which the gates never reach
// with p < 1 − 1e-12).
double lowerGammaRegularized(double a, double x) {
  if (x <= 0.0) return 0.0;
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-16) break;
  }
  return std::min(1.0, sum * std::exp(-x + a * std::log(x) - std::lgamma(a)));
}

}  // namespace

double chi2Cdf(int dof, double x) { return lowerGammaRegularized(0.5 * dof, 0.5 * x); }

double chi2Quantile(int dof, double p) {
  assert(dof >= 1 && p > 0.0 && p < 1.0);
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 50.0;
  while (chi2Cdf(dof, hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2Cdf(dof, mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace sirvio
