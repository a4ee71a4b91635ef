#pragma once

// The band a consistent estimator's NEES falls in (Bar-Shalom, Li, Kirubarajan 2001, §5.4):
// for a d-dimensional error, the NEES of one run is χ²(d); averaged over N independent runs
// it is χ²(d·N)/N. The two-sided band of probability p is [q((1−p)/2), q((1+p)/2)] of that
// distribution; for d = 3, N = 1, p = 0.95 it is [0.216, 9.348].
namespace sirvio {

struct NeesBand {
  double lower = 0.0, upper = 0.0;
  bool contains(double nees) const { return nees >= lower && nees <= upper; }
};

NeesBand neesBand(int dimension, int runs, double probability);

}  // namespace sirvio
