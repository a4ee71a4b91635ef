#include "core/csv.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "test/core/test_files.h"

namespace sirvio {
namespace {

using test::TempDir;

double parse(const std::string& s) {
  double v = 0.0;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

TEST(Csv, FormatDoubleRoundTripsEveryDouble) {
  std::mt19937_64 rng(17);
  for (int i = 0; i < 20000; ++i) {
    // Random bit patterns cover subnormals, huge and tiny exponents alike.
    const uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string text = csv::formatDouble(v);
    EXPECT_EQ(parse(text), v) << text;
  }
  for (double v : {0.0, -0.0, 1.0, 0.1, 3.721, std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::denorm_min(), 1e-300})
    EXPECT_EQ(parse(csv::formatDouble(v)), v);
  EXPECT_EQ(csv::formatDouble(0.5), "0.5");
  EXPECT_EQ(csv::formatDouble(1500000000.0), "1500000000");
  EXPECT_EQ(csv::formatDouble(0.1), "0.10000000000000001");  // 17 significant digits
}

TEST(Csv, SkipsCommentsBlankLinesAndCarriageReturns) {
  TempDir dir;
  test::writeFile(dir / "a.csv", "#header\r\n\r\n1, 2 ,3\r\n   \n# later comment\n4,,6\n");
  csv::Reader in(dir / "a.csv");
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.line(), 3);
  ASSERT_EQ(in.columns(), 3u);
  EXPECT_EQ(in.field(1), "2");
  EXPECT_EQ(in.field(2), "3");
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.line(), 6);
  EXPECT_EQ(in.field(1), "");
  EXPECT_FALSE(in.next());
}

TEST(Csv, BlankSeparatedRows) {
  TempDir dir;
  test::writeFile(dir / "a.txt", "  1 \t 2   3\n");
  csv::Reader in(dir / "a.txt", ' ');
  ASSERT_TRUE(in.next());
  ASSERT_EQ(in.columns(), 3u);
  EXPECT_EQ(in.field(0), "1");
  EXPECT_EQ(in.field(2), "3");
}

TEST(Csv, CheckedNumbers) {
  TempDir dir;
  test::writeFile(dir / "a.csv",
                  "x,1.5,+5,9223372036854775808,-7,1e999,inf,-nan,18446744073709551615, 12 \n");
  csv::Reader in(dir / "a.csv");
  ASSERT_TRUE(in.next());
  EXPECT_SIRVIO_ERROR(in.int64At(0, "a"), "a.csv:1", "a: expected an integer, got 'x'");
  EXPECT_SIRVIO_ERROR(in.int64At(1, "b"), "expected an integer, got '1.5'");
  EXPECT_SIRVIO_ERROR(in.int64At(2, "c"), "got '+5'");
  EXPECT_SIRVIO_ERROR(in.int64At(3, "d"), "got '9223372036854775808'");
  EXPECT_EQ(in.int64At(4, "e"), -7);
  EXPECT_SIRVIO_ERROR(in.uint64At(4, "e"), "non-negative integer");
  EXPECT_EQ(in.uint64At(8, "f"), std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(in.int64At(9, "g"), 12);
  EXPECT_EQ(in.doubleAt(1, "b"), 1.5);
  EXPECT_SIRVIO_ERROR(in.doubleAt(5, "h"), "h: expected a number, got '1e999'");
  EXPECT_SIRVIO_ERROR(in.doubleAt(6, "i"), "i: expected a finite number, got 'inf'");
  EXPECT_TRUE(std::isinf(in.anyDoubleAt(6, "i")));
  EXPECT_TRUE(std::isnan(in.anyDoubleAt(7, "j")));
  EXPECT_SIRVIO_ERROR(in.expectColumns(3), "a.csv:1", "expected 3 columns, got 10");
}

// Found by fuzzing (docs/reliability.md): stamps beyond +-2^62 ns cannot be written back,
// and two stamps 100 ns apart at Unix-epoch times are one time in seconds.
TEST(Csv, TimestampsAreBoundedAndIncreaseInSeconds) {
  TempDir dir;
  test::writeFile(dir / "t.csv", "4611686018427387904,4611686018427387905,-4611686018427387905\n");
  csv::Reader in(dir / "t.csv");
  ASSERT_TRUE(in.next());
  EXPECT_EQ(in.timestampAt(0), int64_t{1} << 62);
  EXPECT_SIRVIO_ERROR(in.timestampAt(1), "t.csv:1", "beyond +-2^62 ns");
  EXPECT_SIRVIO_ERROR(in.timestampAt(2), "beyond +-2^62 ns");
  const int64_t euroc = 1403636579758555392;
  EXPECT_NO_THROW(in.expectAfter(euroc + 5000000, euroc));  // 200 Hz
  EXPECT_NO_THROW(in.expectAfter(1, 0));
  EXPECT_SIRVIO_ERROR(in.expectAfter(euroc + 100, euroc), "t.csv:1", "same time in seconds");
  EXPECT_SIRVIO_ERROR(in.expectAfter(euroc, euroc), "duplicate timestamp");
  EXPECT_SIRVIO_ERROR(in.expectAfter(euroc - 1, euroc), "goes back in time");
}

// Found by fuzzing: a NUL byte quoted in a reason cut what() short (a C string).
TEST(Csv, ControlBytesInAMessageAreEscaped) {
  TempDir dir;
  test::writeFile(dir / "c.csv", std::string("1\0x,\x1b[2J\n", 9));
  csv::Reader in(dir / "c.csv");
  ASSERT_TRUE(in.next());
  EXPECT_SIRVIO_ERROR(in.int64At(0, "a"), "c.csv:1", "got '1\\x00x'");
  EXPECT_SIRVIO_ERROR(in.doubleAt(1, "b"), "got '\\x1b[2J'");
}

TEST(Csv, MissingFile) {
  TempDir dir;
  EXPECT_SIRVIO_ERROR(csv::Reader(dir / "none.csv"), "none.csv", "file not found");
}

}  // namespace
}  // namespace sirvio
