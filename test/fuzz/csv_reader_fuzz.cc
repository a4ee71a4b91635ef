// csv::Reader (core/csv.h). The first byte picks the separator (even: ',', odd: ' ' as TUM
// files); the rest is the file. Every row: at least one field, fields trimmed of blanks and
// '\r', no field holds the separator, a blank-separated row has no empty field, line numbers
// increase; every numeric accessor returns what its contract says or throws Error.
#include <cmath>

#include "core/csv.h"
#include "test/fuzz/fuzz_support.h"

using namespace sirvio;

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

void checkRow(const csv::Reader& in, char separator) {
  FUZZ_EXPECT(in.columns() >= 1, "a data row without fields");
  for (size_t i = 0; i < in.columns(); ++i) {
    const std::string_view f = in.field(i);
    FUZZ_EXPECT(f.find('\n') == std::string_view::npos, "a field holds a newline");
    FUZZ_EXPECT(f.find(separator) == std::string_view::npos || separator == ' ',
                "a field holds the separator");
    if (!f.empty()) {
      FUZZ_EXPECT(!isBlank(f.front()) && !isBlank(f.back()), "a field is not trimmed");
    }
    if (separator == ' ') FUZZ_EXPECT(!f.empty(), "an empty field in a blank-separated row");
    fuzz::readsOrRejects([&] { in.int64At(i, "int"); }, in.path());
    fuzz::readsOrRejects([&] { in.uint64At(i, "uint"); }, in.path());
    fuzz::readsOrRejects([&] { FUZZ_EXPECT(std::isfinite(in.doubleAt(i, "x")), "doubleAt not finite"); },
                         in.path());
    fuzz::readsOrRejects([&] { in.anyDoubleAt(i, "x"); }, in.path());
  }
  FUZZ_EXPECT(!in.field(0).empty() ? in.field(0).front() != '#' : true,
              "a comment line came back as data");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const char separator = (data[0] & 1) ? ' ' : ',';
  const std::string path = fuzz::scratchDir() + "/tokens.csv";
  fuzz::writeFile(path, data + 1, size - 1);
  size_t rows = 0;
  fuzz::readsOrRejects(
      [&] {
        csv::Reader in(path, separator);
        int last_line = 0;
        while (in.next()) {
          FUZZ_EXPECT(in.line() > last_line, "line numbers do not increase");
          last_line = in.line();
          checkRow(in, separator);
          ++rows;
        }
        FUZZ_EXPECT(rows <= size, "more rows than bytes");
      },
      path);
  return 0;
}
