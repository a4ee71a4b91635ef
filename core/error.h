#pragma once

#include <stdexcept>
#include <string>

namespace sirvio {

// The one exception type for bad user input (files, configs, measurements). It names where
// the problem is (file and line, when there is one) and why; apps print what() and exit
// non-zero. Programming errors stay assert()s. Control bytes (a file's NUL or escape
// characters quoted in a reason) are written as \xNN in what() and reason().
class Error : public std::runtime_error {
 public:
  // line <= 0 means "no line": the whole file, or no file at all.
  Error(std::string file, int line, std::string reason);
  explicit Error(std::string reason) : Error("", 0, std::move(reason)) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string reason_;
};

}  // namespace sirvio
