// Before every include, so that the inline functions of the headers get it too: no FMA
// contraction in any clone, for bit-identical results with and without FMA hardware.
#pragma GCC optimize("fp-contract=off")
// Vector arguments and returns never cross a call (all helpers are inlined, internal).
#pragma GCC diagnostic ignored "-Wpsabi"

#include "sim/render/albedo_kernel.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "sim/terrain/value_noise.h"

// The kernel (albedo_kernel_lanes.h) works on 16 pixels at a time in GCC vector types, one octave at a time over a
// chunk of pixels; a pixel outside an octave's band gets weight 0 instead of a branch. It is
// cloned for AVX-512 and AVX2 with a plain x86-64 fallback chosen at load time (a 16-lane
// operation is then two AVX2 or four SSE ones). Values are bit-identical between the clones,
// between lanes and for any chunk: lane-wise IEEE operations only, no FMA (pragma above), and
// an octave or a vector is skipped only where every pixel would have had weight 0, which
// changes no bit.
namespace sirvio::sim::albedo_kernel {
namespace {

// Some lane set: OR of the halves down to 4 lanes (a vector test, not a store and reload).
using Mask1 = int32_t __attribute__((vector_size(4)));
using Mask4 = int32_t __attribute__((vector_size(16)));
using Mask16 = int32_t __attribute__((vector_size(64)));
[[gnu::always_inline]] inline bool any(const Mask1& m) { return m[0] != 0; }
[[gnu::always_inline]] inline bool any(const Mask4& m) { return (m[0] | m[1] | m[2] | m[3]) != 0; }
[[gnu::always_inline]] inline bool any(const Mask16& mask) {
  using Mask8 = int32_t __attribute__((vector_size(32)));
  const Mask8 a = __builtin_shufflevector(mask, mask, 0, 1, 2, 3, 4, 5, 6, 7) |
                  __builtin_shufflevector(mask, mask, 8, 9, 10, 11, 12, 13, 14, 15);
  return any(__builtin_shufflevector(a, a, 0, 1, 2, 3) | __builtin_shufflevector(a, a, 4, 5, 6, 7));
}

// 16 lanes for batches; 1 for a single pixel (value()), where 16 copies of it would cost
// twice as much.
namespace lanes16 {
constexpr int kLanes = 16;
#include "sim/render/albedo_kernel_lanes.h"
}  // namespace lanes16
namespace lanes1 {
constexpr int kLanes = 1;
#include "sim/render/albedo_kernel_lanes.h"
}  // namespace lanes1

}  // namespace

__attribute__((target_clones("avx512f", "avx2", "default"))) void evaluate(const Params& p,
                                                                            const double* x,
                                                                            const double* y,
                                                                            const double* footprint,
                                                                            double* out, int n) {
  if (n == 1)
    lanes1::run(p, x, y, footprint, out, n);
  else
    lanes16::run(p, x, y, footprint, out, n);
}

}  // namespace sirvio::sim::albedo_kernel
