#pragma once
// A particle run from a case: warmup, then sample; progress on stderr; checkpoints at the
// case's interval and on SIGINT/SIGTERM; resume from the folder's checkpoint; summary.json.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::particles {

struct RunOptions {
  std::filesystem::path out;
  bool overwrite = false;  ///< start afresh over a finished run or a foreign checkpoint
  bool progress = true;    ///< progress lines on stderr for runs longer than a few seconds
};

/// Runs (or resumes) the case into `options.out` and returns the summary it wrote.
/// Throws InputError for a bad request, RuntimeFailure on failure or interruption (after
/// writing a checkpoint that the same command resumes).
nlohmann::json run_simulation(const Case& c, const RunOptions& options);

}  // namespace zerog::particles
