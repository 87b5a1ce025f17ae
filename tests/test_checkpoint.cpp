// Checkpoints (checkpoint.bin) and sampler states (sampler.bin): an undamaged one resumes to
// exactly the uninterrupted run's result; a damaged one (a flipped byte, a cut, an edit with
// the checksum recomputed) gives DamagedCheckpoint, never a crash, a hang or another result.
// The reproduced defects one by one, then a fuzzer of real checkpoints whose every try runs
// in a child process (so that a crash or a hang is counted, not suffered): ZEROG_FUZZ_TRIES
// tries (default 240; the `long` CTest label runs many more).
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/particles/checkpoint.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"
#include "zerog/particles/random.hpp"
#include "zerog/particles/run.hpp"

namespace {
using namespace zerog;
using namespace zerog::particles;
namespace fs = std::filesystem;

// 300 disks at packing fraction 0.065 between thermal walls: 18000 collisions, 280 snapshots,
// a few hundredths of a second.
const std::string kCase =
    "[physics]\nL_sigma = 60\nN = 300\nalpha = 0.9\nalpha_w = 0.7\n"
    "[particles]\nwarmup = 20\nsample = 100\ngrid = [4, 4]\nsample_interval = 2\ncheckpoint_interval = 0\n";

Case make_case(const std::vector<Override>& set = {}) { return parse_case(kCase, "test", set); }

FieldGrid grid_of(const Case& c) {
  return {c.particles.grid[0], c.particles.grid[1], c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma};
}

fs::path scratch(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / "zerog_checkpoint_tests" / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

/// What a resumed run must reproduce of the uninterrupted one.
struct Result {
  std::string state_checksum;
  std::uint64_t collisions = 0, events = 0;
  int snapshots = 0;
  double u_max = 0;
  bool operator==(const Result&) const = default;
};

Result result_of(const nlohmann::json& summary) {
  return {summary["state_checksum"].get<std::string>(), summary["collisions"].get<std::uint64_t>(),
          summary["events"].get<std::uint64_t>(), summary["snapshots"].get<int>(), summary["u_max"].get<double>()};
}

const Result& uninterrupted() {
  static const Result result = result_of(run_simulation(make_case(), {scratch("uninterrupted"), true, false}));
  return result;
}

/// Where run_simulation's event loop stands after `stop` pair collisions (or at the
/// post-processing, if the run has fewer): the same steps and snapshots in the same order.
struct RunState {
  explicit RunState(const Case& c, std::uint64_t stop)
      : engine(EngineSettings::from_case(c)), sampler(grid_of(c)), interval(c.particles.sample_interval),
        log_step(log_interval(c)) {
    progress.kinetic_energy_start = engine.kinetic_energy();
    progress.potential_energy_start = engine.potential_energy();
    for (; progress.phase < 2; ++progress.phase) {
      const RunLength& length = progress.phase == 0 ? c.particles.warmup : c.particles.sample;
      const std::uint64_t target = progress.phase_start_collisions + phase_collisions(length, engine.size());
      while (engine.tally().pair_collisions < target) {
        if (engine.tally().pair_collisions >= stop) return;
        if (engine.next_event_time() > progress.next_log) {  // a row of the time series, as run_simulation's
          LogRow row;
          row.time = progress.next_log;
          row.phase = progress.phase;
          row.pair_collisions = engine.tally().pair_collisions;
          row.kinetic_energy = engine.kinetic_energy();
          progress.log.push_back(row);
          progress.next_log = static_cast<double>(progress.log.size()) * log_step;
        } else if (progress.phase == 1 && engine.next_event_time() > progress.next_snapshot) {
          sampler.add(engine, progress.next_snapshot);
          progress.next_snapshot += interval;
        } else {
          engine.step();
        }
      }
      engine.synchronise();
      progress.phase_start_collisions = engine.tally().pair_collisions;
      progress.phase_start_time = engine.time();
      progress.next_snapshot = engine.time() + interval;
    }
  }
  void write(const Case& c, const fs::path& file) const {
    write_checkpoint(file, c.parameters, progress, engine, sampler);
  }
  std::size_t sampler_bytes() const {
    std::ostringstream out;
    sampler.save(out);
    return out.str().size();
  }

  Engine engine;
  FieldSampler sampler;
  double interval, log_step;
  Progress progress;
};

std::uint64_t warmup_collisions(const Case& c) { return phase_collisions(c.particles.warmup, c.derived.N); }
std::uint64_t all_collisions(const Case& c) { return warmup_collisions(c) + phase_collisions(c.particles.sample, c.derived.N); }

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
template <typename T>
T get(const std::string& bytes, std::size_t at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof value);
  return value;
}
template <typename T>
void put(std::string& bytes, std::size_t at, T value) {
  std::memcpy(bytes.data() + at, &value, sizeof value);
}
/// The prelude's length and checksum made to fit the (edited) payload again.
void reseal(std::string& bytes) {
  put<std::uint64_t>(bytes, 8, bytes.size() - kPayloadOffset);
  put<std::uint64_t>(bytes, 16, file_checksum(std::string_view(bytes).substr(kPayloadOffset)));
}
/// The one place of a double's bits in a file.
std::size_t find_double(const std::string& bytes, double x) {
  const std::string pattern(reinterpret_cast<const char*>(&x), sizeof x);
  const std::size_t at = bytes.find(pattern);
  EXPECT_NE(at, std::string::npos) << x;
  EXPECT_EQ(bytes.find(pattern, at + 1), std::string::npos) << x << " is in the file twice";
  return at;
}

/// Where the fields of a checkpoint are: the progress after the case parameters (its fields
/// in checkpoint.hpp's order, then the time series' rows of 68 bytes), the engine's header
/// after it (engine.cpp, Engine::save), the sampler state at the end (fields.cpp,
/// FieldSampler::save).
struct Layout {
  Layout(const std::string& bytes, std::size_t sampler_bytes)
      : progress(kPayloadOffset + 8 + get<std::uint64_t>(bytes, kPayloadOffset)),
        engine(progress + kFirstRow + 68 * get<std::uint64_t>(bytes, progress + kRows)),
        sampler(bytes.size() - sampler_bytes) {}
  static constexpr std::size_t kPhase = 0, kPhaseStartCollisions = 4, kPhaseStartTime = 12, kLoopSeconds = 20,
                               kKineticStart = 28, kPotentialStart = 36, kNextSnapshot = 44, kSamplingSeconds = 52,
                               kNextLog = 60, kRows = 68, kFirstRow = 76;
  static constexpr std::size_t kDisks = 8, kSide = 16, kCells = 24, kStorage = 28, kNow = 29, kOrigin = 37,
                               kAdaptedAt = 45, kRandom = 53, kEvents = 85, kPairCollisions = 93, kCrossings = 101,
                               kStale = 109, kWallHits = 117, kWallEnergy = 149, kCollisionLoss = 181,
                               kSidewallLoss = 189, kVirial = 197;
  static constexpr std::size_t kBlocksDone = 0, kPerBlock = 4, kInCurrent = 8, kSnapshots = 12, kCurrentLength = 16,
                               kFirstCount = 24;
  std::size_t progress, engine, sampler;
};

/// Resumes the case from `folder`'s checkpoint: the DamagedCheckpoint it throws, or a failure.
std::string damage_reported(const Case& c, const fs::path& folder) {
  try {
    run_simulation(c, {folder, false, false});
  } catch (const DamagedCheckpoint& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("truncated or damaged"), std::string::npos) << message;
    EXPECT_NE(message.find("--overwrite"), std::string::npos) << message;
    EXPECT_NE(message.find((folder / "checkpoint.bin").string()), std::string::npos) << message;
    return message;
  }
  ADD_FAILURE() << "the damaged checkpoint was resumed";
  return {};
}

/// A checkpoint of the case where RunState(stop) stands, edited by `edit` and resealed.
fs::path edited_checkpoint(const std::string& name, const Case& c, std::uint64_t stop,
                           const std::function<void(std::string&, const Layout&, const RunState&)>& edit) {
  const fs::path folder = scratch(name);
  const RunState state(c, stop);
  state.write(c, folder / "checkpoint.bin");
  std::string bytes = read_bytes(folder / "checkpoint.bin");
  edit(bytes, Layout(bytes, state.sampler_bytes()), state);
  reseal(bytes);
  write_bytes(folder / "checkpoint.bin", bytes);
  return folder;
}

TEST(Checkpoint, ResumesBitForBitFromEveryPhase) {
  const Case c = make_case();
  const std::uint64_t warmup = warmup_collisions(c), all = all_collisions(c);
  for (const std::uint64_t stop : {warmup / 2, warmup, warmup + (all - warmup) * 4 / 5, all}) {
    const fs::path folder = scratch("every_phase");
    const RunState state(c, stop);
    state.write(c, folder / "checkpoint.bin");
    const auto summary = run_simulation(c, {folder, false, false});
    EXPECT_TRUE(summary["resumed"].get<bool>());
    EXPECT_EQ(result_of(summary), uninterrupted()) << "from phase " << state.progress.phase << " at " << stop;
    EXPECT_FALSE(fs::exists(folder / "checkpoint.bin"));
  }
}

// The reproduced defects, each with its edit and the checksum recomputed.

TEST(Checkpoint, SamplerBlockCountBeyondItsStoreIsDamaged) {  // was SIGSEGV
  const Case c = make_case();
  const auto folder = edited_checkpoint("blocks_done", c, all_collisions(c) * 9 / 10, [](auto& bytes, const Layout& at, auto&) {
    put<std::int32_t>(bytes, at.sampler + Layout::kBlocksDone, 1000);
  });
  EXPECT_NE(damage_reported(c, folder).find("field sampler"), std::string::npos);
}

TEST(Checkpoint, SamplerFileBlockCountBeyondItsStoreIsDamaged) {  // was a read past the buffer, exit 0
  const Case c = make_case();
  const fs::path out = scratch("replicas");
  run_replicas(c, 1, {out, true, false}, 0, 1);
  const fs::path file = replica_folder(out, 0) / "sampler.bin";
  std::string bytes = read_bytes(file);
  put<std::int32_t>(bytes, kPayloadOffset + 8 + Layout::kBlocksDone, 100000);
  reseal(bytes);
  write_bytes(file, bytes);
  for (const bool combine : {true, false}) {
    try {
      if (combine) combine_replicas(c, 1, {out, false, false});
      else run_replicas(c, 1, {out, false, false}, 0, 1);
      ADD_FAILURE() << "the damaged sampler state was used";
    } catch (const DamagedCheckpoint& e) {
      EXPECT_NE(std::string(e.what()).find(file.string() + ": the sampler state is truncated or damaged"),
                std::string::npos) << e.what();
    }
  }
}

TEST(Checkpoint, NaNPositionIsDamaged) {  // was exit 0
  const Case c = make_case();
  // At the start of the sample the state is synchronised: stored positions are position().
  const auto folder = edited_checkpoint("nan_position", c, warmup_collisions(c), [](auto& bytes, auto&, const RunState& s) {
    put(bytes, find_double(bytes, s.engine.position(17)[0]), std::numeric_limits<double>::quiet_NaN());
  });
  EXPECT_NE(damage_reported(c, folder).find("disk 17"), std::string::npos);
}

TEST(Checkpoint, SpeedBeyondAnyTheCaseReachesIsDamaged) {  // 1e200 was exit 0 with u_max 7.7e194
  const Case c = make_case();
  const auto folder = edited_checkpoint("fast_disk", c, warmup_collisions(c), [](auto& bytes, auto&, const RunState& s) {
    put(bytes, find_double(bytes, s.engine.velocity(17)[1]), 1e200);
  });
  EXPECT_NE(damage_reported(c, folder).find("speed"), std::string::npos);
}

TEST(Checkpoint, SampleCompleteBeforeItsEndIsDamaged) {  // phase 2 "finished" at 69 % of the collisions
  const Case c = make_case();
  const fs::path folder = scratch("early_phase_2");
  RunState state(c, all_collisions(c) * 69 / 100);
  state.progress.phase = 2;
  state.write(c, folder / "checkpoint.bin");
  EXPECT_NE(damage_reported(c, folder).find("progress"), std::string::npos);
}

TEST(Checkpoint, PhaseStartAfterTheCollisionsIsDamaged) {  // phase_start_collisions = 2^63 never ended
  const Case c = make_case();
  const fs::path folder = scratch("phase_start");
  RunState state(c, all_collisions(c) / 2);
  state.progress.phase_start_collisions = std::uint64_t{1} << 63;
  state.write(c, folder / "checkpoint.bin");
  EXPECT_NE(damage_reported(c, folder).find("progress"), std::string::npos);
}

TEST(Checkpoint, DamagedLengthAllocatesNothing) {  // a length of 2^27 doubles took 1 GB before failing
  const Case c = make_case();
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  for (const std::size_t field : {Layout::kCurrentLength, std::size_t{0}}) {
    const auto folder = edited_checkpoint("length", c, all_collisions(c) / 2, [&](auto& bytes, const Layout& at, auto&) {
      if (field == 0) put<std::uint64_t>(bytes, kPayloadOffset, std::uint64_t{1} << 40);  // the case parameters'
      else put<std::uint64_t>(bytes, at.sampler + field, std::uint64_t{1} << 27);
    });
    damage_reported(c, folder);
  }
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "kilobytes more at the peak";
}

TEST(Checkpoint, CheckpointOfAnotherFormatVersionSaysSo) {
  const Case c = make_case();
  const fs::path folder = scratch("old_format");
  // Format 5: the case parameters' length and JSON first, no prelude.
  const std::string header = c.parameters.dump();
  std::string old(8, '\0');
  put<std::uint64_t>(old, 0, header.size());
  write_bytes(folder / "checkpoint.bin", old + header + std::string(4096, '\0'));
  try {
    run_simulation(c, {folder, false, false});
    ADD_FAILURE() << "resumed";
  } catch (const DamagedCheckpoint& e) {
    EXPECT_NE(std::string(e.what()).find("not a checkpoint of this version of zerog"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, FlippedBitsAndCutsFailTheChecksumOrTheLength) {
  const Case c = make_case();
  const fs::path folder = scratch("flipped");
  RunState(c, all_collisions(c) / 2).write(c, folder / "checkpoint.bin");
  const std::string original = read_bytes(folder / "checkpoint.bin");
  std::string flipped = original;
  flipped[original.size() / 2] ^= 0x10;
  write_bytes(folder / "checkpoint.bin", flipped);
  EXPECT_NE(damage_reported(c, folder).find("checksum"), std::string::npos);
  write_bytes(folder / "checkpoint.bin", original.substr(0, original.size() - 1000));
  EXPECT_NE(damage_reported(c, folder).find("prelude says"), std::string::npos);
}

TEST(Checkpoint, CheckpointOfAnotherCaseIsInputError) {
  const Case c = make_case();
  const fs::path folder = scratch("another_case");
  RunState(c, 100).write(c, folder / "checkpoint.bin");
  EXPECT_THROW(run_simulation(make_case({{"physics.alpha", "0.8"}}), {folder, false, false}), InputError);
  // How often to checkpoint is not part of the case's identity.
  EXPECT_EQ(result_of(run_simulation(make_case({{"particles.checkpoint_interval", "60"}}), {folder, false, false})),
            uninterrupted());
}

// Child processes: a crash or a hang of one try is counted, not suffered.

enum class Outcome { same, changed, damaged, other_failure, input_error, other_exception, signal, hang };

/// Runs `body` in a child process (stderr to `log`) for at most `seconds`; its exit code is
/// the Outcome's index.
Outcome in_child(const std::function<Outcome()>& body, const fs::path& log, double seconds) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) ::dup2(fd, 2);
    std::_Exit(static_cast<int>(body()));
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return Outcome::hang;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (WIFSIGNALED(status)) return Outcome::signal;
  const int code = WEXITSTATUS(status);
  return code <= static_cast<int>(Outcome::other_exception) ? static_cast<Outcome>(code) : Outcome::other_exception;
}

/// What `same()` gives (true: the expected result), or the exception it throws, as an Outcome.
template <typename Same>
Outcome outcome_of(Same same) {
  try {
    return same() ? Outcome::same : Outcome::changed;
  } catch (const DamagedCheckpoint&) {
    return Outcome::damaged;
  } catch (const InputError&) {
    return Outcome::input_error;
  } catch (const RuntimeFailure&) {
    return Outcome::other_failure;
  } catch (...) {
    return Outcome::other_exception;
  }
}

/// What a resume from `folder` gives, as an Outcome (in the child).
Outcome resume(const Case& c, const fs::path& folder, const Result& expected) {
  return outcome_of([&] { return result_of(run_simulation(c, {folder, false, false})) == expected; });
}

/// The sampler state and interval a sampler.bin holds, as bytes (equal states, equal bytes).
std::string sampler_digest(const FieldSampler& sampler, double interval) {
  std::ostringstream out;
  out.write(reinterpret_cast<const char*>(&interval), sizeof interval);
  sampler.save(out);
  return out.str();
}

Outcome load_sampler(const Case& c, const fs::path& file, const std::string& expected) {
  return outcome_of([&] {
    FieldSampler sampler(grid_of(c));
    const double interval = read_sampler_file(file, c.derived.N, sampler);
    sampler.finish(interval, nlohmann::json::object());  // what combine_replicas does with it
    return sampler_digest(sampler, interval) == expected;
  });
}

/// The damage of a try. Flips and cuts keep the prelude: the checksum or the length must
/// catch them. Invalid edits set a field to a value outside what a run can hold and reseal:
/// validation must catch them. Random edits put any value anywhere and reseal: they may
/// make another valid state (a changed result is then counted, not a fault), but never a
/// crash or a hang.
enum class Damage { flips, cuts, invalid_edits, random_edits };
constexpr const char* kDamageNames[] = {"flips", "cuts", "invalid edits", "random edits"};

struct Counts {
  std::array<int, 8> by_outcome{};
  int tried = 0;
};

/// The fields of a file that invalid edits set, each with values it cannot hold.
struct InvalidEdit {
  std::size_t at;
  std::vector<std::string> values;  // the bytes to put there
};
template <typename T>
std::string bytes_of(T value) {
  return std::string(reinterpret_cast<const char*>(&value), sizeof value);
}

std::vector<InvalidEdit> invalid_edits_of_checkpoint(const std::string& bytes, const Layout& at, const RunState& s) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto doubles = [&](std::initializer_list<double> v) {
    std::vector<std::string> out;
    for (double x : v) out.push_back(bytes_of(x));
    return out;
  };
  const auto ints = [&](std::initializer_list<std::int32_t> v) {
    std::vector<std::string> out;
    for (auto x : v) out.push_back(bytes_of(x));
    return out;
  };
  const auto u64 = [&](std::initializer_list<std::uint64_t> v) {
    std::vector<std::string> out;
    for (auto x : v) out.push_back(bytes_of(x));
    return out;
  };
  const Progress& p = s.progress;
  const std::uint64_t collisions = s.engine.tally().pair_collisions, events = s.engine.tally().events;
  const std::size_t P = at.progress, E = at.engine, S = at.sampler;
  std::vector<InvalidEdit> edits = {
      {P + Layout::kPhase, ints({-1, 3, 1000, p.phase == 2 ? 1 : 2})},
      {P + Layout::kFirstRow + 68, doubles({nan, -1, 1e300})},  // the second row's time, off its schedule
      {P + Layout::kFirstRow + 68 + 8, ints({-1, 5})},          // its phase
      {P + Layout::kPhaseStartCollisions, u64({collisions + 1, std::uint64_t{1} << 63, ~std::uint64_t{0}})},
      {P + Layout::kPhaseStartTime, doubles({nan, inf, -1, 1e300})},
      {P + Layout::kLoopSeconds, doubles({nan, -1, inf})},
      {P + Layout::kKineticStart, doubles({nan, std::nextafter(p.kinetic_energy_start, inf)})},
      {P + Layout::kPotentialStart, doubles({nan, std::nextafter(p.potential_energy_start, inf)})},
      {P + Layout::kNextSnapshot, doubles({nan, -1, p.next_snapshot + 10 * s.interval})},
      {P + Layout::kSamplingSeconds, doubles({nan, -1, 2 * p.loop_seconds + 1})},
      {P + Layout::kNextLog, doubles({nan, -1, p.next_log + 10 * s.log_step})},
      {P + Layout::kRows, u64({p.log.size() + 1, std::uint64_t{1} << 40, ~std::uint64_t{0}})},
      {E + Layout::kDisks, u64({static_cast<std::uint64_t>(s.engine.size()) + 1, 0, ~std::uint64_t{0}})},
      {E + Layout::kSide, doubles({nan, 120})},
      {E + Layout::kCells, ints({0, -1, 40000, 1 << 30})},
      {E + Layout::kStorage, {std::string(1, '\0'), std::string(1, '\3'), std::string(1, '\xff')}},
      {E + Layout::kNow, doubles({nan, -1, inf})},
      {E + Layout::kOrigin, doubles({nan, -1, inf})},
      {E + Layout::kAdaptedAt, doubles({nan, -1, 1e300})},
      {E + Layout::kRandom, {std::string(32, '\0')}},
      {E + Layout::kEvents, u64({events + 1, events - 1})},
      {E + Layout::kPairCollisions, u64({collisions + 1})},
      {E + Layout::kCrossings, u64({s.engine.tally().cell_crossings + 1})},
      {E + Layout::kStale, u64({s.engine.tally().stale_events + 1})},
      {E + Layout::kWallHits, u64({s.engine.tally().wall_collisions[0] + 1})},
      {E + Layout::kWallEnergy, doubles({1.0, nan})},  // the left wall is inelastic: it gives none
      {E + Layout::kCollisionLoss, doubles({nan, -1})},
      {E + Layout::kSidewallLoss, doubles({nan, -1})},
      {E + Layout::kVirial, doubles({nan, inf})},
      {S + Layout::kBlocksDone, ints({-1, 256, 1000, 100000})},
      {S + Layout::kPerBlock, ints({0, -1, 3, 1 << 30})},
      {S + Layout::kInCurrent, ints({-1, get<std::int32_t>(bytes, S + Layout::kInCurrent) + 1})},
      {S + Layout::kSnapshots, ints({-1, s.sampler.snapshots() + 1})},
      {S + Layout::kCurrentLength, u64({std::uint64_t{1} << 27, 0, 16 * 11 + 1})},
      {S + Layout::kFirstCount, doubles({nan, -1, 0.5, get<double>(bytes, S + Layout::kFirstCount) + 1})},
  };
  // Disks, where the stored state is the state now: at the start of a phase (synchronised).
  if (p.phase > 0 && collisions == p.phase_start_collisions) {
    const double L = s.engine.settings().L;
    for (const std::int64_t i : {std::int64_t{0}, s.engine.size() / 2, s.engine.size() - 1}) {
      const Vec r = s.engine.position(i), v = s.engine.velocity(i), other = s.engine.position((i + 1) % s.engine.size());
      edits.push_back({find_double(bytes, r[0]), doubles({nan, -5, L + 5, 1e200, other[0]})});
      edits.push_back({find_double(bytes, r[1]), doubles({nan, inf, 0.1, other[1]})});
      edits.push_back({find_double(bytes, v[0]), doubles({nan, inf, 1e200, 1e5})});
    }
  }
  return edits;
}

std::vector<InvalidEdit> invalid_edits_of_sampler_file(const std::string& bytes, const FieldSampler& sampler) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t S = kPayloadOffset + 8;
  return {
      {kPayloadOffset, {bytes_of(nan), bytes_of(0.0), bytes_of(-2.0), bytes_of(std::numeric_limits<double>::infinity())}},
      {S + Layout::kBlocksDone, {bytes_of(-1), bytes_of(256), bytes_of(100000)}},
      {S + Layout::kPerBlock, {bytes_of(0), bytes_of(3), bytes_of(1 << 30)}},
      {S + Layout::kSnapshots, {bytes_of(sampler.snapshots() + 1)}},
      {S + Layout::kCurrentLength, {bytes_of(std::uint64_t{1} << 27)}},
      {S + Layout::kFirstCount, {bytes_of(nan), bytes_of(get<double>(bytes, S + Layout::kFirstCount) + 1)}},
  };
}

std::string damaged_copy(const std::string& original, const std::vector<InvalidEdit>& edits, Damage damage,
                         Random& random) {
  std::string bytes = original;
  const auto below = [&](std::size_t n) { return static_cast<std::size_t>(random.uniform() * static_cast<double>(n)); };
  switch (damage) {
    case Damage::flips:
      for (std::size_t k = 0, flips = 1 + below(4); k < flips; ++k) bytes[below(bytes.size())] ^= static_cast<char>(1 << below(8));
      return bytes;
    case Damage::cuts: {
      const std::size_t kind = below(4);
      if (kind < 2) bytes.resize(below(bytes.size()));  // as a full disk leaves it
      else for (std::size_t k = 0, n = 1 + below(64); k < n; ++k) bytes.push_back(static_cast<char>(below(256)));
      if (kind % 2 == 1 && bytes.size() >= kPayloadOffset) reseal(bytes);  // and the prelude made to fit
      return bytes;
    }
    case Damage::invalid_edits: {
      const InvalidEdit& edit = edits[below(edits.size())];
      const std::string& value = edit.values[below(edit.values.size())];
      bytes.replace(edit.at, value.size(), value);
      reseal(bytes);
      return bytes;
    }
    case Damage::random_edits: {
      const std::size_t width = std::array<std::size_t, 3>{1, 4, 8}[below(3)];
      const std::size_t at = kPayloadOffset + below(bytes.size() - kPayloadOffset - width + 1);
      std::uint64_t word = 0;
      std::memcpy(&word, bytes.data() + at, width);
      switch (below(5)) {
        case 0: word = random.next(); break;
        case 1: word ^= std::uint64_t{1} << below(8 * width); break;
        case 2: word += 1; break;
        case 3: word = 0; break;
        default: word = ~std::uint64_t{0}; break;
      }
      std::memcpy(bytes.data() + at, &word, width);
      reseal(bytes);
      return bytes;
    }
  }
  return bytes;
}

int fuzz_tries() {
  const char* tries = std::getenv("ZEROG_FUZZ_TRIES");
  return tries != nullptr ? std::atoi(tries) : 240;
}

TEST(CheckpointFuzz, DamagedFilesNeverCrashHangOrChangeTheResult) {
  const Case c = make_case();
  const Result& expected = uninterrupted();
  const std::uint64_t warmup = warmup_collisions(c), all = all_collisions(c);
  const fs::path work = scratch("fuzz");
  // Real checkpoints: mid-warmup, at the start of the sample (synchronised, no snapshots),
  // late in the sample (blocks of snapshots), in the post-processing; and a sampler.bin.
  struct Subject {
    std::string name, bytes;
    std::vector<InvalidEdit> edits;
    bool sampler_file = false;
  };
  std::vector<Subject> subjects;
  for (const std::uint64_t stop : {warmup / 2, warmup, warmup + (all - warmup) * 9 / 10, all}) {
    const RunState state(c, stop);
    state.write(c, work / "checkpoint.bin");
    const std::string bytes = read_bytes(work / "checkpoint.bin");
    subjects.push_back({"checkpoint.bin in phase " + std::to_string(state.progress.phase) + " at " +
                            std::to_string(state.engine.tally().pair_collisions) + " collisions",
                        bytes, invalid_edits_of_checkpoint(bytes, Layout(bytes, state.sampler_bytes()), state)});
  }
  const RunState finished(c, all);
  write_sampler_file(work / "sampler.bin", c.particles.sample_interval, finished.sampler);
  const std::string sampler_bytes = read_bytes(work / "sampler.bin");
  const std::string sampler_expected = sampler_digest(finished.sampler, c.particles.sample_interval);
  subjects.push_back({"sampler.bin", sampler_bytes, invalid_edits_of_sampler_file(sampler_bytes, finished.sampler), true});

  const auto start = std::chrono::steady_clock::now();
  write_bytes(work / "checkpoint.bin", subjects[0].bytes);
  ASSERT_EQ(resume(c, work, expected), Outcome::same);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double limit = 20 + 50 * seconds;  // far beyond any resume of this run, sanitised or not

  Random random(2024);
  const int tries = fuzz_tries();
  std::vector<std::vector<Counts>> counts(subjects.size(), std::vector<Counts>(4));
  std::vector<std::string> faults;
  for (int k = 0; k < tries; ++k) {
    const std::size_t which = static_cast<std::size_t>(k) % subjects.size();
    const auto damage = static_cast<Damage>(static_cast<std::size_t>(k) / subjects.size() % 4);
    const Subject& subject = subjects[which];
    const fs::path folder = work / "try";
    fs::remove_all(folder);
    fs::create_directories(folder);
    const fs::path file = folder / (subject.sampler_file ? "sampler.bin" : "checkpoint.bin");
    write_bytes(file, damaged_copy(subject.bytes, subject.edits, damage, random));
    const Outcome outcome = in_child(
        [&] { return subject.sampler_file ? load_sampler(c, file, sampler_expected) : resume(c, folder, expected); },
        work / "child.log", limit);
    Counts& count = counts[which][static_cast<int>(damage)];
    ++count.tried;
    ++count.by_outcome[static_cast<int>(outcome)];
    // Only random edits may make another valid state; nothing may crash, hang or escape.
    const bool fault = outcome == Outcome::signal || outcome == Outcome::hang || outcome == Outcome::other_exception ||
                       (damage != Damage::random_edits && (outcome == Outcome::changed || outcome == Outcome::other_failure));
    if (fault && faults.size() < 10) {
      const fs::path kept = work / ("fault-" + std::to_string(k) + ".bin");
      fs::copy_file(file, kept, fs::copy_options::overwrite_existing);
      faults.push_back("try " + std::to_string(k) + " (" + subject.name + ", " + kDamageNames[static_cast<int>(damage)] +
                       "): outcome " + std::to_string(static_cast<int>(outcome)) + ", file kept as " + kept.string() +
                       "; " + read_bytes(work / "child.log").substr(0, 2000));
    }
  }
  // The counts, to be quoted: exit 0 (same result, or another for a valid state a random edit
  // made), exit 1 (DamagedCheckpoint, or another failure of the run), exit 2 (InputError).
  Counts total;
  std::printf("%-40s %-14s %6s %6s %9s %9s %9s %6s %9s %6s %5s\n", "file", "damage", "tried", "exit0", "exit0-new",
              "exit1-dmg", "exit1-oth", "exit2", "other-exc", "signal", "hang");
  for (std::size_t s = 0; s < subjects.size(); ++s)
    for (int d = 0; d < 4; ++d) {
      const Counts& n = counts[s][d];
      const auto& o = n.by_outcome;
      std::printf("%-40s %-14s %6d %6d %9d %9d %9d %6d %9d %6d %5d\n", subjects[s].name.c_str(), kDamageNames[d],
                  n.tried, o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7]);
      total.tried += n.tried;
      for (int k = 0; k < 8; ++k) total.by_outcome[k] += o[k];
    }
  const auto& o = total.by_outcome;
  std::printf("fuzz: tried %d | exit 0 %d (same result %d, another valid state %d) | exit 1 %d (DamagedCheckpoint %d, "
              "other failure %d) | exit 2 %d | other exception %d | signal %d | hang %d\n",
              total.tried, o[0] + o[1], o[0], o[1], o[2] + o[3], o[2], o[3], o[4], o[5], o[6], o[7]);
  for (const auto& fault : faults) ADD_FAILURE() << fault;
}

// A signal in the post-processing: a checkpoint of phase 2 that resumes straight to it.
TEST(Checkpoint, SignalInThePostProcessingResumesStraightToIt) {
  // A grid whose fields take over a second after an event loop of a few hundredths.
  const Case c = make_case({{"particles.grid", "[100, 100]"}});
  const Result expected = result_of(run_simulation(c, {scratch("post_uninterrupted"), true, false}));
  const fs::path folder = scratch("post_interrupted");
  std::string message;
  Progress progress;
  // The signal's delay, until it lands in the post-processing: longer after one that came in
  // the event loop (or before the run took signals), shorter after one the run outlived.
  int delay = 200;
  for (int attempt = 0; attempt < 8 && progress.phase != 2; ++attempt) {
    fs::remove_all(folder);
    fs::create_directories(folder);
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
      try {
        run_simulation(c, {folder, false, false});
      } catch (const RuntimeFailure& e) {
        std::ofstream(folder / "message.txt") << e.what();
        std::_Exit(1);
      }
      std::_Exit(0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      delay /= 2;
      continue;
    }
    if (!WIFEXITED(status)) {
      delay *= 2;
      continue;
    }
    ASSERT_EQ(WEXITSTATUS(status), 1);
    message = read_bytes(folder / "message.txt");
    Engine engine(EngineSettings::from_case(c));
    FieldSampler sampler(grid_of(c));
    progress = read_checkpoint(folder / "checkpoint.bin", c, c.particles.sample_interval, engine, sampler);
    if (progress.phase != 2) delay *= 2;
  }
  ASSERT_EQ(progress.phase, 2) << "the signal never landed in the post-processing";
  EXPECT_NE(message.find("interrupted by signal 15 in the post-processing"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(folder / "summary.json"));
  const auto summary = run_simulation(c, {folder, false, false});
  EXPECT_TRUE(summary["resumed"].get<bool>());
  EXPECT_EQ(result_of(summary), expected);
}

}  // namespace
