#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <fmt/format.h>

#include <mpi.h>

#include "commands.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/core/version.hpp"
#ifdef ZEROG_WITH_CONTINUUM
#include "zerog/continuum/petsc_environment.hpp"
#endif

namespace zerog::app {

Case CaseOptions::load() const {
  std::vector<Override> overrides;
  for (const auto& s : set) overrides.push_back(parse_override(s));
  return load_case(file, overrides);
}

std::vector<std::string>& solver_options() {
  static std::vector<std::string> options;
  return options;
}

void add_case_options(CLI::App& command, CaseOptions& options) {
  command.add_option("case", options.file, "Case file (TOML); see README.md for its keys")->required();
  command.add_option("--set", options.set,
                     "Override a case key by dotted path, e.g. --set physics.alpha=0.9 (repeatable)");
}

void add_output_options(CLI::App& command, OutputOptions& options) {
  command.add_option("--out", options.out, "Output folder")->default_val(options.out);
  command.add_flag("--overwrite", options.overwrite, "Reuse an --out folder that holds a finished run");
}

MpiWorld::MpiWorld() {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
}

MpiWorld::~MpiWorld() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (!finalised) MPI_Finalize();
}

void MpiWorld::run_everywhere(const std::function<void()>& work) const {
  std::exception_ptr failure;
  try {
    work();
  } catch (...) {
    failure = std::current_exception();
  }
  int failed = failure ? rank + 1 : 0, first_failed = 0;
  MPI_Allreduce(&failed, &first_failed, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (failure) std::rethrow_exception(failure);
  if (first_failed != 0) throw RuntimeFailure(fmt::format("rank {} failed (its message is above)", first_failed - 1));
}

std::function<void(const std::string&)> progress_lines(const std::string& command, int rank, bool quiet) {
  if (quiet || rank != 0) return [](const std::string&) {};
  const auto begin = std::chrono::steady_clock::now();
  return [command, begin](const std::string& what) {
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    fmt::print(stderr, "zerog {}: {} ({:.1f} s)\n", command, what, seconds);
  };
}

int prepare_output_on_rank0(const OutputOptions& options) {
  int initialised = 0, rank = 0;
  MPI_Initialized(&initialised);
  if (initialised) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::exception_ptr refusal;
  int outcome = 0;  // 0 ready, 1 a runtime failure, 2 refused
  if (rank == 0) {
    try {
      prepare_output_folder(options.out, options.overwrite || options.extend);
      claim_output_folder(options.out);
      require_writable_folder(options.out);
      if (options.overwrite) clear_previous_outputs(options.out);
    } catch (const InputError&) {
      refusal = std::current_exception(), outcome = 2;
    } catch (const std::exception&) {
      refusal = std::current_exception(), outcome = 1;
    }
  }
  // Every rank learns the outcome before any work: none waits in a collective for rank 0.
  if (initialised) MPI_Bcast(&outcome, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (refusal) std::rethrow_exception(refusal);
  const std::string why = fmt::format("--out {}: rank 0 could not prepare the folder (its message is above)", options.out);
  if (outcome == 2) throw InputError(why);
  if (outcome == 1) throw RuntimeFailure(why);
  return rank;
}

}  // namespace zerog::app

int main(int argc, char** argv) {
  using namespace zerog;
  CLI::App app{"zerog: convection in dilute granular gases (particles, and granular Navier-Stokes, Grad13 and R13).\n"
               "Units: length sigma (disk diameter), mass m, temperature T0 (thermal walls), "
               "time tau = sqrt(m sigma^2 / T0)."};
  std::string version_text = std::string("zerog ") + version();
#ifdef ZEROG_WITH_CONTINUUM
  version_text += " (continuum solvers on " + continuum::library_versions() + ")";
#endif
  app.set_version_flag("--version", version_text);
  app.require_subcommand(1);
  std::vector<app::Action> actions{app::add_check(app), app::add_coefficients(app), app::add_simulate(app),
                                   app::add_plot(app), app::add_compare(app), app::add_sweep(app),
                                   app::add_onset(app)};
#ifdef ZEROG_WITH_CONTINUUM
  actions.push_back(app::add_basestate(app));
  actions.push_back(app::add_stability(app));
  actions.push_back(app::add_threshold(app));
  actions.push_back(app::add_flow(app));
#endif
  // Everything after `--` belongs to PETSc/SLEPc.
  int own = argc;
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--") {
      own = k;
      break;
    }
  for (int k = own + 1; k < argc; ++k) app::solver_options().push_back(argv[k]);
  try {
    app.parse(own, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "zerog: error: %s\nRun 'zerog --help' or 'zerog COMMAND --help'.\n", e.what());
    return 2;
  }
  for (std::size_t i = 0; i < app.get_subcommands({}).size(); ++i) {
    auto* sub = app.get_subcommands({})[i];
    if (!sub->parsed()) continue;
    try {
      return actions[i]();
    } catch (const InputError& e) {
      std::fprintf(stderr, "zerog %s: error: %s\n", sub->get_name().c_str(), e.what());
      return 2;
    } catch (const RuntimeFailure& e) {
      std::fprintf(stderr, "zerog %s: failed: %s\n", sub->get_name().c_str(), e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "zerog %s: internal error: %s\n", sub->get_name().c_str(), e.what());
      return 1;
    }
  }
  return 2;
}
