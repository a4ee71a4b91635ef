#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

// Runs a built program through the shell, for the command-line tests of test/apps/.
namespace sirvio::test {

struct ProgramResult {
  int code = -1;    // exit code; -1 when it did not exit normally
  std::string out;  // stdout and stderr together
};

inline ProgramResult runProgram(const std::string& binary, const std::string& args) {
  const std::string command = binary + " " + args + " 2>&1";
  ProgramResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace sirvio::test
