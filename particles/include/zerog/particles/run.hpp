#pragma once
// A particle run from a case: warmup, then sample; progress on stderr; checkpoints at the
// case's interval and on SIGINT/SIGTERM (in the event loop or in the post-processing of the
// fields); resume from the folder's checkpoint (checkpoint.hpp); summary.json, fields.h5,
// the disks' final configuration (configuration.h5, and one every K snapshots in
// configurations/ if asked), the time series thermo.csv, and optionally the final state
// that --extend continues from.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::particles {

struct RunOptions {
  std::filesystem::path out;
  bool overwrite = false;  ///< start afresh over a finished run or a foreign checkpoint
  bool progress = true;    ///< progress lines on stderr for runs longer than a few seconds
  bool keep_sampler = false;  ///< keep the final sampler state (sampler.bin), for combining replicas
  /// Keep the state at the end of the sample (final_state.bin: engine, sampler, progress), so
  /// that `extend` can continue the run later.
  bool keep_final_state = false;
  /// Continue the finished run in `out` from its final state to the case's longer sample.
  bool extend = false;
};

/// Runs (or resumes) the case into `options.out` and returns the summary it wrote.
/// Throws InputError for a bad request or a checkpoint of another case, DamagedCheckpoint
/// for a damaged checkpoint, RuntimeFailure on failure or interruption (after writing a
/// checkpoint that the same command resumes; the message says "interrupted by signal").
nlohmann::json run_simulation(const Case& c, const RunOptions& options);

}  // namespace zerog::particles

namespace zerog::particles {

/// Replica r of a case: the same case with seed + r.
Case replica_case(const Case& c, int replica);

/// The folder of replica r under a replicated run's folder: out/replica-r.
std::filesystem::path replica_folder(const std::filesystem::path& out, int replica);

/// Whether `folder` holds a finished run of `replica` (its summary and a sampler state that
/// loads); DamagedCheckpoint if its sampler state (sampler.bin) is damaged.
bool replica_finished(const std::filesystem::path& folder, const Case& replica);

/// Runs (or resumes) the replicas r < replicas with (offset + r) % ranks == rank that are not
/// finished, each into replica_folder(options.out, r) with its sampler state kept (`offset`
/// spreads the replicas of several cases evenly over the ranks). A finished replica whose
/// sampler state (sampler.bin) is damaged gives DamagedCheckpoint, as in combine_replicas.
void run_replicas(const Case& c, int replicas, const RunOptions& options, int rank, int ranks, int offset = 0);

/// Combines the finished replicas into options.out/fields.h5 and summary.json: the fields of
/// all the replicas' snapshots with a jackknife over all their blocks, each replica's own
/// figures, and the spread of the amplitudes between replicas beside their error bars.
nlohmann::json combine_replicas(const Case& c, int replicas, const RunOptions& options);

}  // namespace zerog::particles
