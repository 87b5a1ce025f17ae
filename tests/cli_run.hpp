#pragma once
// Runs the zerog program (ZEROG_EXE, set by CMake) with arguments, for the end-to-end tests.
#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

inline Result run(const std::string& arguments) {
  Result r;
  FILE* pipe = popen((std::string(ZEROG_EXE) + " " + arguments + " 2>&1").c_str(), "r");
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) r.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}
