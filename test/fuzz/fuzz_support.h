#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "core/error.h"

// What every harness of test/fuzz shares. A reader given any bytes must either return data
// that satisfies its documented invariants or throw sirvio::Error with a message; anything
// else is a finding. A finding prints what broke and aborts, so that libFuzzer keeps the input
// and the replay test fails.
namespace sirvio::fuzz {

[[noreturn]] void finding(const std::string& what);

// SIRVIO_FUZZ_VERBOSE=1 prints every rejection (to see what a seed or regression does).
bool verbose();

// FUZZ_EXPECT(condition, message): a documented invariant of what the reader returned.
#define FUZZ_EXPECT(condition, message)                                                     \
  do {                                                                                      \
    if (!(condition))                                                                       \
      ::sirvio::fuzz::finding(std::string(__FILE__) + ":" + std::to_string(__LINE__) + ": " + \
                              #condition + ": " + (message));                               \
  } while (0)

// Runs read(); true when it returned, false when it threw sirvio::Error with a non-empty
// message naming the file. Any other exception is a finding.
template <class Read>
bool readsOrRejects(Read&& read, const std::string& file = "") {
  try {
    read();
    return true;
  } catch (const Error& e) {
    if (verbose()) std::fprintf(stderr, "rejected: %s\n", e.what());
    FUZZ_EXPECT(!e.reason().empty(), "sirvio::Error without a reason");
    FUZZ_EXPECT(std::string(e.what()).find(e.reason()) != std::string::npos,
                "what() does not hold the reason");
    if (!file.empty())
      FUZZ_EXPECT(std::string(e.what()).find(file) != std::string::npos,
                  std::string("the message does not name the file: ") + e.what());
    return false;
  } catch (const std::exception& e) {
    finding(std::string("an exception other than sirvio::Error: ") + e.what());
  } catch (...) {
    finding("an exception that is not a std::exception");
  }
}

// A folder of this process for the files a harness writes, removed at exit. It lies under
// TMPDIR (make fuzz points that at /dev/shm when it exists).
const std::string& scratchDir();

// Writes bytes to path (creating its folder), replacing the file.
void writeFile(const std::string& path, const uint8_t* data, size_t size);
void writeFile(const std::string& path, const std::string& text);

// Finite, orthonormal rotation with det +1, last row 0 0 0 1 (tolerance as the readers').
bool isRigid(const Eigen::Isometry3d& T);

// Bitwise-equal doubles, with every NaN equal to every NaN (files may hold nan).
bool sameNumber(double a, double b);

}  // namespace sirvio::fuzz
