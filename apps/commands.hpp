#pragma once
// Each subcommand registers its options on the CLI11 app and returns the action that runs
// it; main() parses, then runs the chosen action and maps errors to exit codes.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "zerog/core/case.hpp"

namespace zerog::app {

using Action = std::function<int()>;

Action add_check(CLI::App& app);
Action add_coefficients(CLI::App& app);
Action add_plot(CLI::App& app);
Action add_simulate(CLI::App& app);
Action add_basestate(CLI::App& app);
Action add_stability(CLI::App& app);
Action add_threshold(CLI::App& app);
Action add_flow(CLI::App& app);

Action add_compare(CLI::App& app);
Action add_sweep(CLI::App& app);
Action add_onset(CLI::App& app);

/// Draws the figures: python3 -m zerog.plot with these arguments; returns its exit status.
int run_plot(const std::vector<std::string>& arguments);

/// Options after `--` on the command line, for PETSc and SLEPc.
std::vector<std::string>& solver_options();

/// The options every case-reading subcommand shares: the case file and `--set` overrides.
struct CaseOptions {
  std::string file;
  std::vector<std::string> set;
  Case load() const;
};
void add_case_options(CLI::App& command, CaseOptions& options);

/// --out and --overwrite of the MPI commands that write one output folder.
struct OutputOptions {
  std::string out;
  bool overwrite = false;
  bool extend = false;  ///< the folder's finished run is to be continued (zerog simulate --extend), not refused
};
void add_output_options(CLI::App& command, OutputOptions& options);

/// MPI for the particle commands that spread work over ranks (initialised unless PETSc has
/// done it; finalised at the end).
struct MpiWorld {
  MpiWorld();
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;
  int rank = 0, ranks = 1;
  /// Runs `work` on every rank, then agrees on the outcome: a rank's own exception is
  /// rethrown there, and the others fail too (naming the rank) instead of waiting for it.
  void run_everywhere(const std::function<void()>& work) const;
};

/// Prepares the --out folder before any work and returns this process's MPI rank (0 without
/// MPI). Rank 0 refuses a finished run without --overwrite, claims the folder (one zerog run
/// per folder), checks that it can write there and, with --overwrite, clears the outputs of
/// the run it replaces; every rank learns the outcome, so a refusal is exit 2 on all of them.
int prepare_output_on_rank0(const OutputOptions& options);

/// Progress lines of a long command on stderr, from rank 0 only: "zerog COMMAND: what
/// (12.3 s)", the time since this call; none with --quiet.
std::function<void(const std::string&)> progress_lines(const std::string& command, int rank, bool quiet);

}  // namespace zerog::app
