// readTumTrajectory (core/trajectory_io.h). Invariants: times finite and strictly
// increasing; velocity and biases zero. What reads is written back with TumTrajectoryWriter
// and must read back with the same bits (every nan equal to every nan).
#include <cmath>

#include "core/trajectory_io.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;

namespace {

std::vector<double> numbers(const NavState& s) {
  return {s.t, s.p_WI.x(), s.p_WI.y(), s.p_WI.z(), s.q_WI.x(), s.q_WI.y(), s.q_WI.z(), s.q_WI.w()};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::scratchDir() + "/trajectory.tum";
  fuzz::writeFile(path, data, size);
  std::vector<NavState> states;
  if (!fuzz::readsOrRejects([&] { states = readTumTrajectory(path); }, path)) return 0;
  for (size_t i = 0; i < states.size(); ++i) {
    const NavState& s = states[i];
    FUZZ_EXPECT(std::isfinite(s.t), "time not finite");
    if (i > 0) FUZZ_EXPECT(s.t > states[i - 1].t, "times do not increase");
    FUZZ_EXPECT(s.v_WI.isZero(0.0) && s.b_g.isZero(0.0) && s.b_a.isZero(0.0),
                "velocity or biases not zero");
  }
  const std::string copy = fuzz::scratchDir() + "/trajectory_copy.tum";
  FUZZ_EXPECT(fuzz::readsOrRejects([&] {
                TumTrajectoryWriter w(copy, true);
                for (const NavState& s : states) w.write(s);
                w.close();
              }),
              "TumTrajectoryWriter refuses states readTumTrajectory accepted");
  std::vector<NavState> back;
  FUZZ_EXPECT(fuzz::readsOrRejects([&] { back = readTumTrajectory(copy); }),
              "a written TUM file does not read");
  FUZZ_EXPECT(back.size() == states.size(), "a different number of states reads back");
  for (size_t i = 0; i < back.size(); ++i) {
    const std::vector<double> a = numbers(states[i]), b = numbers(back[i]);
    for (size_t k = 0; k < a.size(); ++k)
      FUZZ_EXPECT(fuzz::sameNumber(a[k], b[k]), "a state does not read back identical");
  }
  return 0;
}
