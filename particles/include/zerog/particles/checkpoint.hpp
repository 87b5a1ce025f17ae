#pragma once
// The files a run resumes from: checkpoint.bin (where the run stands, the engine and the
// field sampler) and sampler.bin (a finished replica's sampler, for combine_replicas).
//
// Both are a 24-byte prelude, then the payload: 8 bytes naming the file's kind and format
// version, the payload's length (u64) and its checksum (u64, file_checksum), in native byte
// order. checkpoint.bin's payload: the case parameters (u64 length, JSON), the Progress
// (field by field), Engine::save, FieldSampler::save; sampler.bin's: the sample interval
// (double), FieldSampler::save.
//
// A load reads the file's size first and refuses a length beyond it (nothing is allocated
// for a damaged length), verifies the checksum of the whole payload before parsing any of
// it, and then validates every count and state even when the checksum matches (an edit
// with the checksum recomputed): the engine's and the sampler's in their `load`, the
// Progress against the case, the engine and the sampler here. A file that fails any of
// this, or is of another format version, gives DamagedCheckpoint naming the file and how
// to start afresh.
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::particles {

class Engine;
class FieldSampler;

/// One row of a run's time series (thermo.csv), at a scheduled time: the exact tallies and
/// energies then, cumulative from the run's start.
struct LogRow {
  double time = 0;
  std::int32_t phase = 0;
  std::uint64_t pair_collisions = 0, wall_collisions = 0;
  double kinetic_energy = 0, potential_energy = 0;
  double energy_in = 0, energy_loss_collisions = 0, energy_loss_sidewalls = 0;
};

/// Where a run stands; saved in the checkpoint beside the engine and sampler states.
struct Progress {
  int phase = 0;  ///< 0 warmup, 1 sample, 2 post-processing (the event loop is done)
  std::uint64_t phase_start_collisions = 0;
  double phase_start_time = 0;
  double loop_seconds = 0;  ///< wall-clock seconds spent in the event loop, over all resumes
  double kinetic_energy_start = 0, potential_energy_start = 0;
  double next_snapshot = 0;     ///< absolute time of the next field snapshot (sample phase)
  double sampling_seconds = 0;  ///< wall-clock seconds spent taking snapshots
  double next_log = 0;          ///< absolute time of the next row of the time series
  std::vector<LogRow> log;      ///< the time series so far, one row every log_interval(case) from t = 0
};

/// What a checkpoint file is read for: to resume the run that wrote it (the same case), or
/// to extend a finished run from its final state (the same case but for a longer sample).
enum class CheckpointUse { resume, extend };

/// The collisions a phase of `length` collisions per particle takes with `disks` disks.
std::uint64_t phase_collisions(const RunLength& length, std::int64_t disks);

/// What must agree for a checkpoint to be resumed: everything but how often to checkpoint.
nlohmann::json resume_key(nlohmann::json parameters);

/// Writes checkpoint.bin (atomically) for the case of `parameters`.
void write_checkpoint(const std::filesystem::path& file, const nlohmann::json& parameters, const Progress& progress,
                      const Engine& engine, const FieldSampler& sampler);

/// Loads checkpoint `file` of case `c` (snapshots every `interval`) into `engine` and
/// `sampler`, both fresh from the case (the engine's energies at the start are checked
/// against the progress), and returns the progress. InputError if it is a checkpoint of
/// another case (for `extend`: of a case that differs in more than a longer sample);
/// DamagedCheckpoint if it fails its checksum or its validation.
Progress read_checkpoint(const std::filesystem::path& file, const Case& c, double interval, Engine& engine,
                         FieldSampler& sampler, CheckpointUse use = CheckpointUse::resume);

/// Writes sampler.bin (atomically): a finished run's sampler and its sample interval.
void write_sampler_file(const std::filesystem::path& file, double interval, const FieldSampler& sampler);
/// Loads sampler.bin into `sampler` (fresh, of the case's grid; each snapshot of `disks`
/// disks) and returns the sample interval; DamagedCheckpoint if it fails its checksum or its
/// validation.
double read_sampler_file(const std::filesystem::path& file, std::int64_t disks, FieldSampler& sampler);

/// Where a file's payload starts, and its checksum (stored at byte 16): a test that edits a
/// payload re-seals it with these.
inline constexpr std::size_t kPayloadOffset = 24;
std::uint64_t file_checksum(std::string_view payload);

}  // namespace zerog::particles
