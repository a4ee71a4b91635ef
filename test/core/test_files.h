#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "test/support/temp_dir.h"

// File helpers for the core tests: whole-file read/write, line surgery, and a check that a
// call throws sirvio::Error with a given message (the scratch folder TempDir is in
// test/support/temp_dir.h).
namespace sirvio::test {

namespace fs = std::filesystem;

inline void writeFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

inline std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> readLines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline void writeLines(const fs::path& path, const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& line : lines) text += line + "\n";
  writeFile(path, text);
}

// Replaces the 1-based line `number` of a file.
inline void replaceLine(const fs::path& path, int number, const std::string& text) {
  std::vector<std::string> lines = readLines(path);
  ASSERT_LE(number, static_cast<int>(lines.size())) << path;
  lines[number - 1] = text;
  writeLines(path, lines);
}

// Passes when f() throws sirvio::Error whose what() contains every one of `needles`.
template <class F>
::testing::AssertionResult throwsError(F&& f, const std::vector<std::string>& needles) {
  try {
    f();
  } catch (const Error& e) {
    const std::string what = e.what();
    for (const auto& needle : needles)
      if (what.find(needle) == std::string::npos)
        return ::testing::AssertionFailure()
               << "message \"" << what << "\" does not contain \"" << needle << "\"";
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-sirvio exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

}  // namespace sirvio::test

#define EXPECT_SIRVIO_ERROR(statement, ...) \
  EXPECT_TRUE(::sirvio::test::throwsError([&] { statement; }, {__VA_ARGS__}))
