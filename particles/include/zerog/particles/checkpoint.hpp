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

#include <nlohmann/json.hpp>

#include "zerog/core/case.hpp"

namespace zerog::particles {

class Engine;
class FieldSampler;

/// Where a run stands; saved in the checkpoint beside the engine and sampler states.
struct Progress {
  int phase = 0;  ///< 0 warmup, 1 sample, 2 post-processing (the event loop is done)
  std::uint64_t phase_start_collisions = 0;
  double phase_start_time = 0;
  double loop_seconds = 0;  ///< wall-clock seconds spent in the event loop, over all resumes
  double kinetic_energy_start = 0, potential_energy_start = 0;
  double next_snapshot = 0;     ///< absolute time of the next field snapshot (sample phase)
  double sampling_seconds = 0;  ///< wall-clock seconds spent taking snapshots
};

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
/// another case; DamagedCheckpoint if it fails its checksum or its validation.
Progress read_checkpoint(const std::filesystem::path& file, const Case& c, double interval, Engine& engine,
                         FieldSampler& sampler);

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
