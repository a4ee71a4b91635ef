#include "core/time.h"

#include <cmath>

namespace sirvio {

int64_t toNanoseconds(double t) { return std::llround(t * 1e9); }

}  // namespace sirvio
