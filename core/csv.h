#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

// Line-by-line reading and checked parsing of the CSV files sirvio reads (dataset indices,
// estimates, FrameTracks). Every problem is an Error naming the file and the 1-based line.
namespace sirvio::csv {

// 17 significant digits: strtod/from_chars reads the printed text back to the same double.
std::string formatDouble(double value);

// Opens path for writing; refuses an existing file unless overwrite, so no result is lost.
void openOutput(const std::string& path, bool overwrite, std::ofstream& out);
// Flushes and closes out; an Error when anything written was lost (disk full, I/O error).
void closeOutput(const std::string& path, std::ofstream& out);

class Reader {
 public:
  // separator ',' splits at commas; ' ' splits at runs of blanks (TUM files). Fields are
  // trimmed of blanks and of a trailing '\r' (files written on Windows, as some EuRoC ones).
  explicit Reader(const std::string& path, char separator = ',');

  // Advances to the next data row, skipping blank lines and lines starting with '#'.
  bool next();

  const std::string& path() const { return path_; }
  int line() const { return line_; }
  size_t columns() const { return fields_.size(); }
  std::string_view field(size_t i) const { return fields_.at(i); }

  // Throws unless the row has exactly n fields.
  void expectColumns(size_t n) const;
  // An integer field, no sign other than '-', no fraction.
  int64_t int64At(size_t i, const char* name) const;
  uint64_t uint64At(size_t i, const char* name) const;
  // A timestamp in integer nanoseconds, |ns| <= kMaxTimestampNs (core/time.h).
  int64_t timestampAt(size_t i) const;
  // Throws unless ns comes after previous both as integers and in seconds: at Unix-epoch
  // stamps a double holds about 0.2 µs, so two stamps 100 ns apart would be one time.
  void expectAfter(int64_t ns, int64_t previous) const;
  // A finite number.
  double doubleAt(size_t i, const char* name) const;
  // A number that may be nan or inf (estimates of a diverged filter).
  double anyDoubleAt(size_t i, const char* name) const;

  [[noreturn]] void fail(const std::string& reason) const;

 private:
  std::string path_;
  char separator_;
  std::ifstream in_;
  std::string text_;
  std::vector<std::string_view> fields_;
  int line_ = 0;
};

}  // namespace sirvio::csv
