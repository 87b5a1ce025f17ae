#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include "commands.hpp"
#include "zerog/core/errors.hpp"

namespace zerog::app {

namespace {

/// The figures' script: $ZEROG_SCRIPTS_DIR, else share/zerog beside an installed program
/// (cmake --install), else the source tree's scripts/ the program was built from.
std::filesystem::path plot_script() {
  namespace fs = std::filesystem;
  if (const char* from_env = std::getenv("ZEROG_SCRIPTS_DIR")) return fs::path(from_env) / "zerog_plot.py";
  std::error_code ec;
  const fs::path program = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = program.parent_path().parent_path() / "share" / "zerog" / "zerog_plot.py";
    if (fs::exists(installed, ec)) return installed;
  }
  return fs::path(ZEROG_SCRIPTS_DIR) / "zerog_plot.py";
}

}  // namespace

int run_plot_script(const std::vector<std::string>& arguments) {
  namespace fs = std::filesystem;
  const fs::path script = plot_script();
  if (!fs::exists(script)) throw RuntimeFailure(fmt::format("plot script {} is missing", script.string()));
  // Debian's numpy, h5py and matplotlib are importable from /usr/bin/python3 only.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> storage{python, script.string()};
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
  if (!WIFEXITED(status)) throw RuntimeFailure("the plot script was killed");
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
    return run_plot_script(arguments);
  };
}

}  // namespace zerog::app
