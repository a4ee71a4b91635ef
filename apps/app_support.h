#pragma once

#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"

// What every sirvio program does around its body: accept --long-option as well as gflags'
// --long_option, and turn any error into one line on stderr and exit code 1 (nothing aborts
// on bad input).
namespace sirvio::apps {

// Rewrites "--draw-every=3" to "--draw_every=3" in place; values are left alone.
class FlagSpellings {
 public:
  FlagSpellings(int argc, char** argv) : args_(argv, argv + argc) {
    for (auto& a : args_) {
      if (a.rfind("--", 0) == 0)
        for (size_t i = 2; i < a.size() && a[i] != '='; ++i)
          if (a[i] == '-') a[i] = '_';
      pointers_.push_back(a.data());
    }
    argc_ = static_cast<int>(pointers_.size());
    argv_ = pointers_.data();
  }
  int* argc() { return &argc_; }
  char*** argv() { return &argv_; }

 private:
  std::vector<std::string> args_;
  std::vector<char*> pointers_;
  int argc_ = 0;
  char** argv_ = nullptr;
};

// Runs body; a sirvio::Error (file:line: reason) or any other exception (filesystem, OpenCV)
// becomes "name: message" on stderr and exit code 1. before_message runs first (e.g. to end
// an open progress line).
inline int runReportingErrors(const char* name, const std::function<int()>& body,
                              const std::function<void()>& before_message = {}) {
  try {
    return body();
  } catch (const std::exception& e) {
    if (before_message) before_message();
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  }
}

}  // namespace sirvio::apps
