#include "zerog/particles/checkpoint.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <streambuf>
#include <vector>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/run_identity.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"
#include "binary_io.hpp"

namespace zerog::particles {
namespace fs = std::filesystem;
using binary::read_raw;
using binary::write_raw;

namespace {

/// The kinds and format versions (6: checksummed and validated, earlier formats had none;
/// the checkpoint 7: the walls' momentum in the engine's tally; 8: the time series).
constexpr char kCheckpointMagic[8] = {'Z', 'G', 'C', 'H', 'E', 'C', 'K', '8'};
constexpr char kSamplerMagic[8] = {'Z', 'G', 'S', 'A', 'M', 'P', 'L', '6'};
/// The case parameters of a checkpoint are a few kilobytes of JSON.
constexpr std::uint64_t kMaxHeaderBytes = 1 << 20;

/// A 64-bit checksum of a byte stream, eight bytes at a time: xxHash64's round and final
/// avalanche on one lane. Each round is a bijection of the state for a given word, so a
/// change within one eight-byte word always changes the checksum.
class Checksum {
 public:
  void add(const char* data, std::size_t size) {
    length_ += size;
    while (size > 0) {
      if (pending_ == 0) {
        for (; size >= 8; data += 8, size -= 8) {
          std::uint64_t word;
          std::memcpy(&word, data, 8);
          state_ = round(state_, word);
        }
        if (size == 0) break;
      }
      buffer_[pending_++] = *data++;
      --size;
      if (pending_ == 8) {
        std::uint64_t word;
        std::memcpy(&word, buffer_.data(), 8);
        state_ = round(state_, word);
        pending_ = 0;
      }
    }
  }
  std::uint64_t value() const {
    std::uint64_t h = state_;
    if (pending_ > 0) {
      std::uint64_t word = 0;
      std::memcpy(&word, buffer_.data(), pending_);
      h = round(h, word);
    }
    h = round(h, length_);
    h ^= h >> 33, h *= 0xc2b2ae3d27d4eb4fULL;
    h ^= h >> 29, h *= 0x165667b19e3779f9ULL;
    return h ^ (h >> 32);
  }
  std::uint64_t length() const { return length_; }

 private:
  static std::uint64_t round(std::uint64_t h, std::uint64_t word) {
    h ^= word * 0xc2b2ae3d27d4eb4fULL;
    h = (h << 31) | (h >> 33);
    return h * 0x9e3779b185ebca87ULL;
  }
  std::uint64_t state_ = 0x27d4eb2f165667c5ULL, length_ = 0;
  std::array<char, 8> buffer_{};
  std::size_t pending_ = 0;
};

/// Passes what is written on to a file and sums it into a checksum.
class ChecksummedOutput : public std::streambuf {
 public:
  explicit ChecksummedOutput(std::streambuf* file) : file_(file) {}
  const Checksum& checksum() const { return checksum_; }

 protected:
  std::streamsize xsputn(const char* data, std::streamsize size) override {
    checksum_.add(data, static_cast<std::size_t>(size));
    return file_->sputn(data, size);
  }
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char byte = traits_type::to_char_type(c);
    return xsputn(&byte, 1) == 1 ? c : traits_type::eof();
  }

 private:
  std::streambuf* file_;
  Checksum checksum_;
};

/// Writes a file of the given kind atomically: the prelude, then the payload `write` puts
/// out, then the payload's length and checksum into the prelude.
template <typename Write>
void write_sealed(const fs::path& file, const char (&magic)[8], const char* kind, Write&& write) {
  write_atomically(file, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(magic, sizeof magic);
    const std::array<std::uint64_t, 2> unsealed{};
    write_raw(out, unsealed);
    ChecksummedOutput payload_buffer(out.rdbuf());
    std::ostream payload(&payload_buffer);
    write(payload);
    payload.flush();
    out.seekp(sizeof magic);
    write_raw(out, payload_buffer.checksum().length());
    write_raw(out, payload_buffer.checksum().value());
    out.flush();
    if (!payload || !out) throw RuntimeFailure(fmt::format("{}: cannot write the {}", file.string(), kind));
  });
}

DamagedCheckpoint damaged_file(const fs::path& file, const char* kind, const std::string& what) {
  return DamagedCheckpoint(fmt::format("{}: the {} is truncated or damaged ({}); rerun with --overwrite to start "
                                       "afresh", file.string(), kind, what));
}

/// Opens a file of the given kind at its payload, after checking its format version, that
/// its length is the file's, and its checksum; DamagedCheckpoint otherwise.
std::ifstream open_sealed(const fs::path& file, const char (&magic)[8], const char* kind) {
  std::error_code ec;
  const std::uint64_t size = fs::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  if (ec || !in) throw RuntimeFailure(fmt::format("{}: cannot read the {}", file.string(), kind));
  char stored_magic[sizeof magic];
  std::uint64_t length = 0, checksum = 0;
  in.read(stored_magic, sizeof stored_magic);
  read_raw(in, length);
  read_raw(in, checksum);
  if (!in || size < kPayloadOffset)
    throw damaged_file(file, kind, fmt::format("{} bytes, fewer than its {}-byte prelude", size, kPayloadOffset));
  if (std::memcmp(stored_magic, magic, sizeof magic) != 0)
    throw DamagedCheckpoint(fmt::format("{}: not a {} of this version of zerog (format {}): one of another version, "
                                        "or another file; rerun with --overwrite to start afresh",
                                        file.string(), kind, magic[7]));
  if (length != size - kPayloadOffset)
    throw damaged_file(file, kind, fmt::format("{} bytes of content where its prelude says {}", size - kPayloadOffset,
                                               length));
  Checksum sum;
  std::vector<char> chunk(std::size_t{1} << 20);
  for (std::uint64_t left = length; left > 0;) {
    const auto n = static_cast<std::streamsize>(std::min<std::uint64_t>(left, chunk.size()));
    in.read(chunk.data(), n);
    if (!in) throw RuntimeFailure(fmt::format("{}: cannot read the {}", file.string(), kind));
    sum.add(chunk.data(), static_cast<std::size_t>(n));
    left -= static_cast<std::uint64_t>(n);
  }
  if (sum.value() != checksum) throw damaged_file(file, kind, "its checksum does not match its content");
  in.seekg(static_cast<std::streamoff>(kPayloadOffset));
  return in;
}

void require_end(std::istream& in) {
  if (binary::bytes_left(in) != 0 || !in) throw DamagedCheckpoint("bytes are left over after the sampler state");
}

void write_progress(std::ostream& out, const Progress& p) {
  write_raw(out, static_cast<std::int32_t>(p.phase));
  write_raw(out, p.phase_start_collisions);
  for (double x : {p.phase_start_time, p.loop_seconds, p.kinetic_energy_start, p.potential_energy_start,
                   p.next_snapshot, p.sampling_seconds, p.next_log})
    write_raw(out, x);
  write_raw(out, static_cast<std::uint64_t>(p.log.size()));
  for (const LogRow& r : p.log) {
    write_raw(out, r.time), write_raw(out, r.phase), write_raw(out, r.pair_collisions), write_raw(out, r.wall_collisions);
    for (double x : {r.kinetic_energy, r.potential_energy, r.energy_in, r.energy_loss_collisions, r.energy_loss_sidewalls})
      write_raw(out, x);
  }
}

/// The bytes write_progress gives a row of the time series.
constexpr std::uint64_t kLogRowBytes = 8 + 4 + 8 + 8 + 5 * 8;

Progress read_progress(std::istream& in) {
  Progress p;
  std::int32_t phase = 0;
  read_raw(in, phase);
  p.phase = phase;
  read_raw(in, p.phase_start_collisions);
  for (double* x : {&p.phase_start_time, &p.loop_seconds, &p.kinetic_energy_start, &p.potential_energy_start,
                    &p.next_snapshot, &p.sampling_seconds, &p.next_log})
    read_raw(in, *x);
  std::uint64_t rows = 0;
  read_raw(in, rows);
  if (!in || rows > binary::bytes_left(in) / kLogRowBytes)  // a damaged count allocates nothing
    throw DamagedCheckpoint(fmt::format("the progress ends early or counts {} rows of its time series", rows));
  p.log.resize(rows);
  for (LogRow& r : p.log) {
    read_raw(in, r.time), read_raw(in, r.phase), read_raw(in, r.pair_collisions), read_raw(in, r.wall_collisions);
    for (double* x : {&r.kinetic_energy, &r.potential_energy, &r.energy_in, &r.energy_loss_collisions,
                      &r.energy_loss_sidewalls})
      read_raw(in, *x);
  }
  if (!in) throw DamagedCheckpoint("the progress ends early");
  return p;
}

/// DamagedCheckpoint unless the time series is one row every `step` from t = 0 up to now,
/// phases and counters never going back, the next row due one step after the last.
void check_log(const Progress& p, double step, const Engine& engine) {
  const auto damaged = [](const std::string& what) { return DamagedCheckpoint("the time series " + what); };
  const double now = engine.time();
  constexpr double kRoundOff = 1e-9;  // of a sum of many steps
  for (std::size_t k = 0; k < p.log.size(); ++k) {
    const LogRow& r = p.log[k];
    const double due = static_cast<double>(k) * step;
    const bool finite = std::isfinite(r.kinetic_energy) && std::isfinite(r.potential_energy) &&
                        std::isfinite(r.energy_in) && std::isfinite(r.energy_loss_collisions) &&
                        std::isfinite(r.energy_loss_sidewalls);
    const bool ordered = k == 0 || (r.phase >= p.log[k - 1].phase && r.pair_collisions >= p.log[k - 1].pair_collisions &&
                                    r.wall_collisions >= p.log[k - 1].wall_collisions);
    if (!(std::abs(r.time - due) <= kRoundOff * (1 + due)) || r.time > now * (1 + kRoundOff) || !finite || !ordered ||
        r.phase < 0 || r.phase > 1 || r.pair_collisions > engine.tally().pair_collisions)
      throw damaged(fmt::format("has row {} (t = {}) off its schedule (every {} tau), after the particle state (t = {}) "
                                "or with counters going back",
                                k, r.time, step, now));
  }
  const double next = static_cast<double>(p.log.size()) * step;
  if (!(std::abs(p.next_log - next) <= kRoundOff * (1 + next)) || p.next_log < now * (1 - kRoundOff))
    throw damaged(fmt::format("has {} rows and the next due at t = {}, not {}", p.log.size(), p.next_log, next));
}

/// DamagedCheckpoint unless the progress is where run_simulation can stand with this engine
/// and sampler: in a phase, within its length, the phases before it complete, the snapshots
/// on their schedule, the energies at the start those of the case's initial state (`start`,
/// a fresh engine's), and the energy budget closed.
void check_progress(const Progress& p, const Case& c, double interval, const Progress& start, const Engine& engine,
                    const FieldSampler& sampler) {
  const auto damaged = [](const std::string& what) { return DamagedCheckpoint("the progress " + what); };
  const std::uint64_t collisions = engine.tally().pair_collisions;
  const double now = engine.time();
  if (p.phase < 0 || p.phase > 2)
    throw damaged(fmt::format("is in phase {}, not 0 (warmup), 1 (sample) or 2 (post-processing)", p.phase));
  const bool finite = std::isfinite(p.phase_start_time) && std::isfinite(p.loop_seconds) &&
                      std::isfinite(p.next_snapshot) && std::isfinite(p.sampling_seconds);
  // Both sums of clock readings, the sampling's within the loop's.
  if (!finite || !(p.loop_seconds >= 0 && p.sampling_seconds >= 0 && p.sampling_seconds <= p.loop_seconds * (1 + 1e-9)))
    throw damaged("has times or durations that are not finite or out of order");
  if (p.kinetic_energy_start != start.kinetic_energy_start || p.potential_energy_start != start.potential_energy_start)
    throw damaged("has energies at the start other than those of the case's initial state");
  if (!(p.phase_start_collisions <= collisions && p.phase_start_time >= 0 && p.phase_start_time <= now))
    throw damaged(fmt::format("starts its phase (at {} collisions, t = {}) after the particle state ({}, {})",
                              p.phase_start_collisions, p.phase_start_time, collisions, now));
  const auto N = engine.size();
  const RunLength& warmup = c.particles.warmup;
  const RunLength& sample = c.particles.sample;
  const auto by_time = [](const RunLength& l) { return l.unit == RunLength::Unit::time; };
  // The event loop stops a phase at its first event past the end, so the state never is beyond it.
  const auto within = [&](const RunLength& l) {
    return by_time(l) ? now <= p.phase_start_time + l.value : collisions <= p.phase_start_collisions + phase_collisions(l, N);
  };
  const auto length_of = [&](const RunLength& l) { return by_time(l) ? 0 : phase_collisions(l, N); };
  const auto time_of = [&](const RunLength& l) { return by_time(l) ? l.value : 0.0; };
  constexpr double kRoundOff = 1e-12;  // of the times an advance_to and a time-origin reset give
  switch (p.phase) {
    case 0:
      if (p.phase_start_collisions != 0 || p.phase_start_time != 0 || p.next_snapshot != 0 || p.sampling_seconds != 0 ||
          sampler.snapshots() != 0 || !within(warmup))
        throw damaged("is in the warmup with counters past its start or end, or with snapshots");
      break;
    case 1: {
      const bool warmed = by_time(warmup) ? p.phase_start_time >= warmup.value * (1 - kRoundOff)
                                          : p.phase_start_collisions == phase_collisions(warmup, N);
      // Snapshots every interval from the start of the sample, none due before now.
      const double due = p.phase_start_time + (sampler.snapshots() + 1.0) * interval;
      const bool on_schedule = std::abs(p.next_snapshot - due) <= 1e-6 * std::abs(due) && now <= p.next_snapshot;
      if (!warmed || !within(sample) || !on_schedule)
        throw damaged(fmt::format("is in the sample before the warmup's end, past the sample's, or with {} snapshots "
                                  "off their schedule", sampler.snapshots()));
      break;
    }
    default:
      if (p.phase_start_collisions != collisions || p.phase_start_time != now ||
          p.next_snapshot != p.phase_start_time + interval || collisions < length_of(warmup) + length_of(sample) ||
          now < (time_of(warmup) + time_of(sample)) * (1 - kRoundOff))
        throw damaged("says the sample is complete where the counters say it is not");
  }
  const Tally& t = engine.tally();
  double energy_in = 0;
  for (double w : t.wall_energy_in) energy_in += w;
  const double change = engine.kinetic_energy() + engine.potential_energy() -
                        (start.kinetic_energy_start + start.potential_energy_start);
  const double residual = change - (energy_in - t.energy_loss_collisions - t.energy_loss_sidewalls);
  const double scale = std::abs(start.kinetic_energy_start) + std::abs(start.potential_energy_start) +
                       std::abs(energy_in) + t.energy_loss_collisions + t.energy_loss_sidewalls;
  if (!(std::abs(residual) <= 1e-6 * scale))
    throw DamagedCheckpoint(fmt::format("the particle state's energy budget does not close (residual {:.3g} of {:.3g})",
                                        residual, scale));
}

}  // namespace

std::uint64_t phase_collisions(const RunLength& length, std::int64_t disks) {
  return static_cast<std::uint64_t>(std::ceil(length.value * static_cast<double>(disks) / 2.0));
}

nlohmann::json resume_key(nlohmann::json parameters) {
  if (parameters.is_object() && parameters.contains("particles") && parameters["particles"].is_object())
    parameters["particles"].erase("checkpoint_interval");
  return parameters;
}

std::uint64_t file_checksum(std::string_view payload) {
  Checksum sum;
  sum.add(payload.data(), payload.size());
  return sum.value();
}

void write_checkpoint(const fs::path& file, const nlohmann::json& parameters, const Progress& progress,
                      const Engine& engine, const FieldSampler& sampler) {
  write_sealed(file, kCheckpointMagic, "checkpoint", [&](std::ostream& out) {
    const std::string header = parameters.dump();
    write_raw(out, static_cast<std::uint64_t>(header.size()));
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    write_progress(out, progress);
    engine.save(out);
    sampler.save(out);
  });
}

namespace {

/// A case's parameters without its sample's length (either key), and that length.
std::pair<nlohmann::json, nlohmann::json> without_sample(nlohmann::json parameters) {
  parameters = resume_key(std::move(parameters));
  nlohmann::json sample;
  if (parameters.contains("particles") && parameters["particles"].is_object()) {
    sample = parameters["particles"].value("sample", nlohmann::json());
    parameters["particles"].erase("sample");
  }
  return {parameters, sample};
}

/// InputError unless the case `requested` extends the finished run of `found`: the same but
/// for a longer sample in the same unit.
void require_extension(const nlohmann::json& found, const Case& requested, const fs::path& file) {
  const auto [found_rest, found_sample] = without_sample(found);
  const auto [requested_rest, requested_sample] = without_sample(requested.parameters);
  const std::string folder = file.parent_path().string();
  if (found_rest != requested_rest) {
    std::string differences;
    for (const auto& d : parameter_differences(found_rest, requested_rest)) differences += "; " + d;
    throw InputError(fmt::format("--extend: --out {} holds a run of another case ({}); --extend continues a run "
                                 "with a longer sample only", folder, differences.substr(2)));
  }
  const bool same_unit = found_sample.is_object() && requested_sample.is_object() &&
                         found_sample.value("unit", "") == requested_sample.value("unit", "");
  const double before = same_unit ? found_sample.value("value", 0.0) : 0.0;
  const double after = same_unit ? requested_sample.value("value", 0.0) : 0.0;
  const std::string key = requested.particles.sample.unit == RunLength::Unit::time ? "particles.sample_time"
                                                                                   : "particles.sample";
  if (!same_unit)
    throw InputError(fmt::format("--extend: {} = {}: the finished run's sample was set as {}; extend it in the same "
                                 "unit", key, requested.particles.sample.value, found_sample.dump()));
  if (!(after > before))
    throw InputError(fmt::format("--extend: {} = {}: the finished run sampled {:g} already; accepted a longer "
                                 "sample (--set {}=...)", key, after, before, key));
}

}  // namespace

Progress read_checkpoint(const fs::path& file, const Case& c, double interval, Engine& engine,
                         FieldSampler& sampler, CheckpointUse use) {
  std::ifstream in = open_sealed(file, kCheckpointMagic, "checkpoint");
  try {
    std::uint64_t size = 0;
    read_raw(in, size);
    if (!in || size > kMaxHeaderBytes || size > binary::bytes_left(in))
      throw DamagedCheckpoint(fmt::format("its case parameters are {} bytes long", size));
    std::string header(size, '\0');
    in.read(header.data(), static_cast<std::streamsize>(size));
    const auto parameters = nlohmann::json::parse(header, nullptr, false);
    if (parameters.is_discarded()) throw DamagedCheckpoint("its case parameters are not JSON");
    if (use == CheckpointUse::extend) require_extension(parameters, c, file);
    else if (resume_key(parameters) != resume_key(c.parameters))
      throw InputError(fmt::format("--out {}: holds a checkpoint of a different case; use another folder or "
                                   "--overwrite to start afresh", file.parent_path().string()));
    Progress start;
    start.kinetic_energy_start = engine.kinetic_energy();
    start.potential_energy_start = engine.potential_energy();
    const Progress progress = read_progress(in);
    engine.load(in);
    sampler.load(in, engine.size());
    require_end(in);
    check_progress(progress, c, interval, start, engine, sampler);
    check_log(progress, log_interval(c), engine);
    if (use == CheckpointUse::extend && progress.phase != 1)
      throw DamagedCheckpoint(fmt::format("a final state in phase {}, not at the end of the sample", progress.phase));
    return progress;
  } catch (const DamagedCheckpoint& e) {
    throw damaged_file(file, "checkpoint", e.what());
  }
}

void write_sampler_file(const fs::path& file, double interval, const FieldSampler& sampler) {
  write_sealed(file, kSamplerMagic, "sampler state", [&](std::ostream& out) {
    write_raw(out, interval);
    sampler.save(out);
  });
}

double read_sampler_file(const fs::path& file, std::int64_t disks, FieldSampler& sampler) {
  std::ifstream in = open_sealed(file, kSamplerMagic, "sampler state");
  try {
    double interval = 0;
    read_raw(in, interval);
    if (!in || !(interval > 0 && std::isfinite(interval)))
      throw DamagedCheckpoint(fmt::format("its sample interval is {}", interval));
    sampler.load(in, disks);
    require_end(in);
    return interval;
  } catch (const DamagedCheckpoint& e) {
    throw damaged_file(file, "sampler state", e.what());
  }
}

}  // namespace zerog::particles
