#include "core/error.h"

namespace sirvio {
namespace {

// Messages quote bytes from hostile files: control bytes are written as \xNN, so that what()
// (a C string) holds the whole reason and no terminal control sequence gets through.
std::string printable(const std::string& text) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const unsigned char c : text) {
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string formatError(const std::string& file, int line, const std::string& reason) {
  if (file.empty()) return reason;
  if (line <= 0) return file + ": " + reason;
  return file + ":" + std::to_string(line) + ": " + reason;
}

}  // namespace

Error::Error(std::string file, int line, std::string reason)
    : std::runtime_error(formatError(printable(file), line, printable(reason))),
      file_(std::move(file)),
      line_(line),
      reason_(printable(reason)) {}

}  // namespace sirvio
