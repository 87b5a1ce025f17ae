#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include "commands.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::app {

namespace {

/// The folder holding the `zerog` Python package: $ZEROG_PYTHON_DIR, else the one installed
/// beside the program (cmake --install: PREFIX/ZEROG_PYTHON_INSTALL_DIR), else the source
/// tree's python/ the program was built from.
std::filesystem::path python_package_dir() {
  namespace fs = std::filesystem;
  if (const char* from_env = std::getenv("ZEROG_PYTHON_DIR")) return from_env;
  std::error_code ec;
  const fs::path program = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = program.parent_path().parent_path() / ZEROG_PYTHON_INSTALL_DIR;
    if (fs::exists(installed / "zerog" / "plot.py", ec)) return installed;
  }
  return ZEROG_PYTHON_SOURCE_DIR;
}

}  // namespace

int run_plot(const std::vector<std::string>& arguments) {
  namespace fs = std::filesystem;
  const fs::path package = python_package_dir();
  if (!fs::exists(package / "zerog" / "plot.py"))
    throw RuntimeFailure(fmt::format("the zerog Python package is missing from {}", package.string()));
  std::string path = package.string();
  if (const char* earlier = std::getenv("PYTHONPATH"); earlier && *earlier) path += std::string(":") + earlier;
  setenv("PYTHONPATH", path.c_str(), 1);
  // Debian's numpy, h5py and matplotlib are importable from /usr/bin/python3 only.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> storage{python, "-m", "zerog.plot"};
  storage.insert(storage.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    execvp(python.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  if (child < 0 || waitpid(child, &status, 0) < 0) throw RuntimeFailure("cannot start " + python);
  if (!WIFEXITED(status)) throw RuntimeFailure("the figures' Python process was killed");
  return WEXITSTATUS(status);
}

Action add_plot(CLI::App& app) {
  auto* command = app.add_subcommand("plot", "Draw the figures (PNG, in DIR/plots) for an output folder");
  auto folder = std::make_shared<std::string>(), run = std::make_shared<std::string>();
  command->add_option("dir", *folder, "Output folder of a zerog command")->required();
  command->add_option("--particles", *run, "A particle run folder to overlay on a base state (DIR from zerog basestate)");
  return [=] {
    namespace fs = std::filesystem;
    if (!fs::is_directory(*folder)) throw InputError(fmt::format("{}: no such output folder", *folder));
    if (!run->empty() && !fs::is_directory(*run)) throw InputError(fmt::format("--particles {}: no such folder", *run));
    std::vector<std::string> arguments{*folder};
    if (!run->empty()) arguments.push_back(*run);
    return run_plot(arguments);
  };
}

}  // namespace zerog::app
