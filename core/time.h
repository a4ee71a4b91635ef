#pragma once

#include <cstdint>

// The one clock of sirvio. Files and every time-keyed map hold int64 nanoseconds; the
// library's arithmetic uses seconds (double). Both directions are correctly rounded:
//   toSeconds(ns)     = ns / 1e9, one IEEE division of two exact operands (|ns| < 2^53), so
//                       the double nearest to the true time; the same ns always gives the
//                       same bits, whoever converts it (simulator, dataset reader, writer).
//   toNanoseconds(t)  = llround(t · 1e9).
// toNanoseconds(toSeconds(ns)) == ns for every |ns| < 10^14 (about 27 h); EuRoC's
// Unix-epoch stamps (about 1.4·10^18 ns) keep only about 0.2 µs in a double, so match
// measurements by their nanoseconds, never by comparing seconds.
namespace sirvio {

inline double toSeconds(int64_t ns) { return static_cast<double>(ns) / 1e9; }
// The largest |ns| a file may hold (about 146 years from the epoch): toNanoseconds of its
// seconds stays inside int64, so that anything read can be written back.
constexpr int64_t kMaxTimestampNs = int64_t{1} << 62;
int64_t toNanoseconds(double t);

}  // namespace sirvio
