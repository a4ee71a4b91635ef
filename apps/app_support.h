#pragma once

#include <gflags/gflags.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/config.h"
#include "core/error.h"

// What every sirvio program does around its body: accept --long-option as well as gflags'
// --long_option, and turn any error into one line on stderr and exit code 1 (nothing aborts
// on bad input).
namespace sirvio::apps {

// Rewrites "--draw-every=3" to "--draw_every=3" in place; values are left alone. Takes out
// the repeatable "--set section.key=value" (or --set=...) that gflags cannot hold, and
// "--help" / "-h", which print the program's own flags instead of gflags' internal ones.
class FlagSpellings {
 public:
  FlagSpellings(int argc, char** argv) {
    for (int k = 0; k < argc; ++k) {
      std::string a = argv[k];
      if (k > 0 && (a == "--set" || a == "-set")) {
        if (k + 1 < argc) sets_.push_back(argv[++k]);
        else missing_set_value_ = true;
        continue;
      }
      if (k > 0 && a.rfind("--set=", 0) == 0) {
        sets_.push_back(a.substr(6));
        continue;
      }
      if (k > 0 && (a == "--help" || a == "-h" || a == "--helpfull" || a == "--helpshort")) {
        help_ = true;
        continue;
      }
      if (a.rfind("--", 0) == 0)
        for (size_t i = 2; i < a.size() && a[i] != '='; ++i)
          if (a[i] == '-') a[i] = '_';
      args_.push_back(a);
    }
    for (auto& a : args_) pointers_.push_back(a.data());
    argc_ = static_cast<int>(pointers_.size());
    argv_ = pointers_.data();
  }
  int* argc() { return &argc_; }
  char*** argv() { return &argv_; }
  const std::vector<std::string>& sets() const { return sets_; }
  bool helpRequested() const { return help_; }
  bool missingSetValue() const { return missing_set_value_; }

 private:
  std::vector<std::string> args_;
  std::vector<char*> pointers_;
  std::vector<std::string> sets_;
  bool help_ = false;
  bool missing_set_value_ = false;
  int argc_ = 0;
  char** argv_ = nullptr;
};

// What --help prints: the synopsis, the flags defined in the program's own source file
// (main_file is its __FILE__), --set, and an example.
inline void printHelp(const char* synopsis, const char* example, const char* main_file) {
  std::printf("usage: %s\n\nflags:\n", synopsis);
  std::vector<gflags::CommandLineFlagInfo> all;
  gflags::GetAllFlags(&all);
  for (const auto& f : all) {
    if (f.filename != main_file) continue;
    std::printf("  --%s  %s\n      (%s, default: %s)\n", f.name.c_str(), f.description.c_str(),
                f.type.c_str(), f.default_value.empty() ? "\"\"" : f.default_value.c_str());
  }
  std::printf("  --set section.key=value  override one config key, checked like the file's "
              "values (repeatable)\n      e.g. --set frontend.fast_threshold=30\n"
              "  --help  this text\n\nexample:\n  %s\n", example);
}

// Parses the command line the same way in every program. Returns -1 to go on, or the exit
// code to stop with: 0 after --help, 2 for a usage error (message on stderr).
inline int parseCommandLine(FlagSpellings& flags, const char* name, const char* synopsis,
                            const char* example, const char* main_file,
                            bool positional_allowed = false) {
  gflags::SetUsageMessage(synopsis);
  if (flags.helpRequested()) {
    printHelp(synopsis, example, main_file);
    return 0;
  }
  if (flags.missingSetValue()) {
    std::fprintf(stderr, "%s: --set needs section.key=value\nusage: %s\n", name, synopsis);
    return 2;
  }
  gflags::ParseCommandLineFlags(flags.argc(), flags.argv(), true);
  if (!positional_allowed && *flags.argc() != 1) {
    std::fprintf(stderr, "%s: unexpected argument '%s'\nusage: %s\n", name, (*flags.argv())[1],
                 synopsis);
    return 2;
  }
  return -1;
}

// The config file (or none: every module's defaults) with the command line's --set
// overrides applied.
inline ConfigFile loadConfig(const std::string& path, const std::vector<std::string>& sets) {
  ConfigFile config = path.empty() ? ConfigFile::fromString("", "defaults") : ConfigFile::load(path);
  for (const auto& s : sets) config.set(s);
  return config;
}

// Progress on stderr: a bar with the ETA redrawn in place on a terminal, otherwise a plain
// line every `every` steps (logs stay readable), "<unit> done/total  ... ETA ...": the unit
// is what is counted (sirvio_run counts frames, sirvio_mc runs).
class Progress {
 public:
  Progress(size_t total, size_t every, std::string unit = "frame")
      : total_(total), every_(every ? every : 1), unit_(std::move(unit)),
        tty_(::isatty(::fileno(stderr)) != 0), start_(std::chrono::steady_clock::now()),
        last_(start_) {}

  void update(size_t done, const std::string& note) {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = done > 0 && total_ > done ? elapsed * (total_ - done) / done : 0.0;
    if (tty_) {
      if (done != total_ && now - last_ < std::chrono::milliseconds(200)) return;
      last_ = now;
      const int width = 30;
      const int filled = total_ ? static_cast<int>(width * std::min<double>(1.0, double(done) / total_)) : 0;
      std::fprintf(stderr, "\r[%s%s] %s %zu/%zu  ETA %4.0f s  %s   ",
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                   unit_.c_str(), done, total_, eta, note.c_str());
      open_ = true;
    } else if (done % every_ == 0 || done == total_) {
      std::fprintf(stderr, "%s %zu/%zu  %.0f s elapsed, ETA %.0f s%s%s\n", unit_.c_str(), done,
                   total_, elapsed, eta, note.empty() ? "" : "  ", note.c_str());
    }
  }
  // Ends an open bar line.
  void finish() {
    if (open_) std::fprintf(stderr, "\n");
    open_ = false;
  }

 private:
  size_t total_, every_;
  std::string unit_;
  bool tty_;
  bool open_ = false;
  std::chrono::steady_clock::time_point start_, last_;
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
