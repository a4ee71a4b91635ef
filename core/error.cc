#include "core/error.h"

namespace sirvio {
namespace {

std::string formatError(const std::string& file, int line, const std::string& reason) {
  if (file.empty()) return reason;
  if (line <= 0) return file + ": " + reason;
  return file + ":" + std::to_string(line) + ": " + reason;
}

}  // namespace

Error::Error(std::string file, int line, std::string reason)
    : std::runtime_error(formatError(file, line, reason)),
      file_(std::move(file)),
      line_(line),
      reason_(std::move(reason)) {}

}  // namespace sirvio
