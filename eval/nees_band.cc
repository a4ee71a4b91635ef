#include "eval/nees_band.h"

#include "core/chi2.h"
#include "core/error.h"

namespace sirvio {

NeesBand neesBand(int dimension, int runs, double probability) {
  if (dimension < 1 || runs < 1 || !(probability > 0.0 && probability < 1.0))
    throw Error("NEES band: needs dimension >= 1, runs >= 1 and 0 < probability < 1");
  const int dof = dimension * runs;
  const double tail = 0.5 * (1.0 - probability);
  return {chi2Quantile(dof, tail) / runs, chi2Quantile(dof, 1.0 - tail) / runs};
}

}  // namespace sirvio
