// readEstimateCsv (core/trajectory_io.h). Invariants: times finite and strictly increasing;
// the covariance is zero off the diagonal. State values may be nan or inf (a diverged
// filter). What reads is written back with EstimateCsvWriter and must read back with the
// same bits (every nan equal to every nan).
#include <cmath>

#include "core/trajectory_io.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;

namespace {

std::vector<double> numbers(const StateEstimate& e) {
  const NavState& s = e.state;
  std::vector<double> v = {s.t, s.q_WI.w(), s.q_WI.x(), s.q_WI.y(), s.q_WI.z()};
  for (const Eigen::Vector3d* x : {&s.p_WI, &s.v_WI, &s.b_g, &s.b_a})
    v.insert(v.end(), x->data(), x->data() + 3);
  v.insert(v.end(), e.covariance.data(), e.covariance.data() + e.covariance.size());
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::scratchDir() + "/estimates.csv";
  fuzz::writeFile(path, data, size);
  std::vector<StateEstimate> estimates;
  if (!fuzz::readsOrRejects([&] { estimates = readEstimateCsv(path); }, path)) return 0;
  for (size_t i = 0; i < estimates.size(); ++i) {
    const StateEstimate& e = estimates[i];
    FUZZ_EXPECT(std::isfinite(e.state.t), "time not finite");
    if (i > 0) FUZZ_EXPECT(e.state.t > estimates[i - 1].state.t, "times do not increase");
    Matrix15 off = e.covariance;
    off.diagonal().setZero();
    FUZZ_EXPECT(off.isZero(0.0), "covariance not zero off the diagonal");
  }
  const std::string copy = fuzz::scratchDir() + "/estimates_copy.csv";
  FUZZ_EXPECT(fuzz::readsOrRejects([&] {
                EstimateCsvWriter w(copy, true);
                for (const StateEstimate& e : estimates) w.write(e);
                w.close();
              }),
              "EstimateCsvWriter refuses estimates readEstimateCsv accepted");
  std::vector<StateEstimate> back;
  FUZZ_EXPECT(fuzz::readsOrRejects([&] { back = readEstimateCsv(copy); }),
              "a written estimate file does not read");
  FUZZ_EXPECT(back.size() == estimates.size(), "a different number of estimates reads back");
  for (size_t i = 0; i < back.size(); ++i) {
    const std::vector<double> a = numbers(estimates[i]), b = numbers(back[i]);
    for (size_t k = 0; k < a.size(); ++k)
      FUZZ_EXPECT(fuzz::sameNumber(a[k], b[k]), "an estimate does not read back identical");
  }
  return 0;
}
