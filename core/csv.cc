#include "core/csv.h"

#include <charconv>
#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/time.h"

namespace sirvio::csv {
namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

}  // namespace

void openOutput(const std::string& path, bool overwrite, std::ofstream& out) {
  if (std::filesystem::exists(path) && !overwrite)
    throw Error(path, 0, "file exists; pass overwrite to replace it");
  out.open(path, std::ios::trunc);
  if (!out) throw Error(path, 0, "cannot create file");
}

void closeOutput(const std::string& path, std::ofstream& out) {
  if (!out.is_open()) return;
  out.flush();
  const bool ok = static_cast<bool>(out);
  out.close();
  if (!ok) throw Error(path, 0, "write failed");
}

std::string formatDouble(double value) {
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 17);
  return std::string(buffer, result.ptr);
}

Reader::Reader(const std::string& path, char separator) : path_(path), separator_(separator) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path, 0, "file not found");
  in_.open(path);
  if (!in_) throw Error(path, 0, "cannot open file");
}

bool Reader::next() {
  while (std::getline(in_, text_)) {
    ++line_;
    const std::string_view row = trim(text_);
    if (row.empty() || row.front() == '#') continue;
    fields_.clear();
    if (separator_ == ' ') {
      size_t i = 0;
      while (i < row.size()) {
        while (i < row.size() && isBlank(row[i])) ++i;
        const size_t start = i;
        while (i < row.size() && !isBlank(row[i])) ++i;
        if (i > start) fields_.push_back(row.substr(start, i - start));
      }
    } else {
      size_t start = 0;
      for (;;) {
        const size_t end = row.find(separator_, start);
        fields_.push_back(trim(row.substr(start, end == std::string_view::npos ? end : end - start)));
        if (end == std::string_view::npos) break;
        start = end + 1;
      }
    }
    return true;
  }
  if (in_.bad()) throw Error(path_, line_, "read error");
  return false;
}

void Reader::fail(const std::string& reason) const { throw Error(path_, line_, reason); }

void Reader::expectColumns(size_t n) const {
  if (fields_.size() != n)
    fail("expected " + std::to_string(n) + " columns, got " + std::to_string(fields_.size()));
}

int64_t Reader::int64At(size_t i, const char* name) const {
  const std::string_view s = field(i);
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    fail(std::string(name) + ": expected an integer, got " + quoted(s));
  return value;
}

uint64_t Reader::uint64At(size_t i, const char* name) const {
  const std::string_view s = field(i);
  uint64_t value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    fail(std::string(name) + ": expected a non-negative integer, got " + quoted(s));
  return value;
}

int64_t Reader::timestampAt(size_t i) const {
  const int64_t ns = int64At(i, "timestamp");
  if (ns > kMaxTimestampNs || ns < -kMaxTimestampNs)
    fail("timestamp " + std::to_string(ns) + " ns lies beyond +-2^62 ns");
  return ns;
}

void Reader::expectAfter(int64_t ns, int64_t previous) const {
  if (ns == previous) fail("duplicate timestamp " + std::to_string(ns));
  if (ns < previous)
    fail("timestamp " + std::to_string(ns) + " goes back in time (previous " +
         std::to_string(previous) + ")");
  if (!(toSeconds(ns) > toSeconds(previous)))
    fail("timestamp " + std::to_string(ns) + " is the same time in seconds as the previous " +
         std::to_string(previous) + " (a double holds about 0.2 us at these stamps)");
}

double Reader::anyDoubleAt(size_t i, const char* name) const {
  const std::string_view s = field(i);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    fail(std::string(name) + ": expected a number, got " + quoted(s));
  return value;
}

double Reader::doubleAt(size_t i, const char* name) const {
  const double value = anyDoubleAt(i, name);
  if (!std::isfinite(value))
    fail(std::string(name) + ": expected a finite number, got " + quoted(field(i)));
  return value;
}

}  // namespace sirvio::csv
