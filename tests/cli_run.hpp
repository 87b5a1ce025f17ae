#pragma once
// Runs the zerog program (ZEROG_EXE, set by CMake) with arguments, for the end-to-end tests.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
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

/// The whole content of a text file an end-to-end run wrote ("" if it is missing).
inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Writes a case file `name` with `text` into the temporary folder `folder` and returns its path.
inline std::filesystem::path write_case_in(const std::string& folder, const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

#ifdef SOURCE_DIR
/// Runs tests/SCRIPT (Debian's python3) with the source tree and `arguments`: "" when it
/// exits 0, else its output.
inline std::string python_test_failures(const std::string& script, const std::string& arguments) {
  const std::string command = std::string("/usr/bin/python3 ") + SOURCE_DIR + "/tests/" + script + " " + SOURCE_DIR +
                              " " + arguments + " 2>&1";
  std::string output;
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  while (std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? "" : script + " failed:\n" + output;
}

/// zerog.load on an output folder, checked against its files (tests/python_load.py).
inline std::string python_load_failures(const std::filesystem::path& folder, const std::string& kind) {
  return python_test_failures("python_load.py", folder.string() + " " + kind);
}
#endif
