#include "zerog/particles/run.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/version.hpp"
#include "zerog/core/field_file.hpp"
#include "zerog/particles/checkpoint.hpp"
#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"

namespace zerog::particles {
namespace fs = std::filesystem;
namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int signal) { g_signal = signal; }

/// Installs the SIGINT/SIGTERM handlers for the lifetime of a run.
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

const char* phase_name(int phase) { return phase == 0 ? "warmup" : phase == 1 ? "sample" : "post-processing"; }

/// A hash of every position and velocity bit: equal states have equal checksums.
std::string state_checksum(const Engine& e) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    for (int k = 0; k < 8; ++k) h = (h ^ ((bits >> (8 * k)) & 0xff)) * 1099511628211ULL;
  };
  for (std::int64_t i = 0; i < e.size(); ++i) {
    const Vec r = e.position(i), v = e.velocity(i);
    for (int a = 0; a < kDim; ++a) mix(r[a]), mix(v[a]);
  }
  return fmt::format("{:016x}", h);
}

/// The bins of the case's fields.
FieldGrid field_grid(const Case& c) {
  return {c.particles.grid[0], c.particles.grid[1], c.derived.L_sigma, c.derived.L_sigma, c.derived.lambda_sigma};
}

constexpr const char* kSamplerFile = "sampler.bin";
constexpr const char* kFinalStateFile = "final_state.bin";

/// The disks' positions and velocities at time t (no event between the last one and t).
Configuration configuration_at(const Engine& e, double t, const nlohmann::json& parameters) {
  Configuration c;
  c.parameters = parameters;
  c.time = t;
  c.pair_collisions = static_cast<double>(e.tally().pair_collisions);
  c.L_sigma = e.settings().L;
  for (std::int64_t i = 0; i < e.size(); ++i) {
    const Vec r = e.position_at(i, t), v = e.velocity_at(i, t);
    c.positions.insert(c.positions.end(), {r[0], r[1]});
    c.velocities.insert(c.velocities.end(), {v[0], v[1]});
  }
  return c;
}

/// The row of the time series at time t, from the exact tallies and the state at t.
LogRow log_row(const Engine& e, double t, int phase) {
  const Tally& tally = e.tally();
  LogRow row;
  row.time = t;
  row.phase = phase;
  row.pair_collisions = tally.pair_collisions;
  for (int w = 0; w < 4; ++w) row.wall_collisions += tally.wall_collisions[w], row.energy_in += tally.wall_energy_in[w];
  for (std::int64_t i = 0; i < e.size(); ++i) {
    row.kinetic_energy += 0.5 * norm2(e.velocity_at(i, t));
    row.potential_energy += e.settings().gravity * e.position_at(i, t)[1];
  }
  row.energy_loss_collisions = tally.energy_loss_collisions;
  row.energy_loss_sidewalls = tally.energy_loss_sidewalls;
  return row;
}

/// thermo.csv: per row the time, phase, cumulative counts, the kinetic energy and kinetic
/// temperature, and over the interval since the row before the collision rate (pair
/// collisions a disk and tau) and the energy the walls gave and the losses took; the
/// energy budget's residual (in - losses - change since the start) is cumulative.
std::string thermo_csv(const Progress& p, std::int64_t disks) {
  std::string text = "time,phase,pair_collisions,wall_collisions,kinetic_energy,temperature,collision_rate,"
                     "energy_in,energy_loss_collisions,energy_loss_sidewalls,energy_budget_residual\n";
  const double N = static_cast<double>(disks);
  for (std::size_t k = 0; k < p.log.size(); ++k) {
    const LogRow& r = p.log[k];
    const LogRow before = k > 0 ? p.log[k - 1] : r;
    const double dt = r.time - before.time;
    const double residual = (r.kinetic_energy + r.potential_energy - p.kinetic_energy_start - p.potential_energy_start) -
                            (r.energy_in - r.energy_loss_collisions - r.energy_loss_sidewalls);
    text += fmt::format("{:.17g},{},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.6g}\n", r.time,
                        r.phase == 0 ? "warmup" : "sample", r.pair_collisions, r.wall_collisions, r.kinetic_energy,
                        r.kinetic_energy / (0.5 * kDim * N),
                        dt > 0 ? 2.0 * static_cast<double>(r.pair_collisions - before.pair_collisions) / (N * dt) : 0.0,
                        r.energy_in - before.energy_in, r.energy_loss_collisions - before.energy_loss_collisions,
                        r.energy_loss_sidewalls - before.energy_loss_sidewalls, residual);
  }
  return text;
}

/// What the fields add to summary.json.
nlohmann::json field_summary(const FieldResult& fields, double lambda) {
  return {{"u_max", fields.u_max}, {"u_max_err", fields.u_max_err},
          {"mean_abs_vorticity", fields.mean_abs_vorticity}, {"mean_abs_vorticity_err", fields.mean_abs_vorticity_err},
          {"amplitudes", amplitudes_json(fields.amplitudes)},
          {"n_cells", fields.cells.size()}, {"cells", cells_json(fields.cells, lambda)},
          {"n_flow_centers", fields.flow_centres.size()}, {"flow_centers", flow_centres_json(fields.flow_centres, lambda)},
          {"steady_state", fields.steady_state}, {"T_min", fields.T_min}, {"T_max", fields.T_max},
          {"correlation_time", fields.correlation_time}, {"blocks", fields.blocks},
          {"snapshots_per_block", fields.snapshots_per_block}, {"error_bars_reliable", fields.error_bars_reliable},
          {"positions_unit", "lambda"}};
}

void warn_about(const FieldResult& fields, const char* warmup_key, const char* sample_key) {
  if (!fields.steady_state)
    fmt::print(stderr, "zerog simulate: WARNING: the kinetic energy drifts between the two halves of the "
                       "sample: the fields were not sampled in a steady state; lengthen {}\n", warmup_key);
  if (!fields.error_bars_reliable)
    fmt::print(stderr, "zerog simulate: warning: only {} blocks of two correlation times ({:.4g} tau): "
                       "the error bars are rough; lengthen {}\n", fields.blocks, fields.correlation_time, sample_key);
}

}  // namespace

nlohmann::json run_simulation(const Case& c, const RunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const fs::path checkpoint = options.out / "checkpoint.bin", final_state = options.out / kFinalStateFile;
  prepare_output_folder(options.out, options.overwrite || options.extend);
  Engine engine(EngineSettings::from_case(c));
  FieldSampler sampler(field_grid(c));
  const double interval = sample_interval(c), log_step = log_interval(c);
  const Vec momentum_start = engine.momentum();  // the initial state is the case's, resumed or not
  Progress progress;
  progress.kinetic_energy_start = engine.kinetic_energy();
  progress.potential_energy_start = engine.potential_energy();
  bool resumed = false;
  nlohmann::json extended_from;
  if (options.extend) {
    std::error_code ec;
    if (!fs::exists(options.out / "summary.json", ec) || !fs::exists(final_state, ec))
      throw InputError(fmt::format("--extend: --out {} holds no finished run with its final state ({}); run it "
                                   "without --extend first", options.out.string(), kFinalStateFile));
    extended_from = read_json(options.out / "summary.json")["parameters"]["particles"]["sample"];
  }
  if (fs::exists(checkpoint) && !options.overwrite) {
    progress = read_checkpoint(checkpoint, c, interval, engine, sampler);
    resumed = true;
    fmt::print(stderr, "zerog simulate: resuming {} at {} collisions, t = {:.6g} tau\n",
               phase_name(progress.phase), engine.tally().pair_collisions, engine.time());
  } else if (options.extend) {
    progress = read_checkpoint(final_state, c, interval, engine, sampler, CheckpointUse::extend);
    resumed = true;
    if (options.progress)
      fmt::print(stderr, "zerog simulate: extending the sample from t = {:.6g} tau, {} collisions, {} snapshots\n",
                 engine.time(), engine.tally().pair_collisions, sampler.snapshots());
  }
  if (c.particles.configuration_every > 0) fs::create_directories(options.out / "configurations");
  const auto write_time_series = [&] { write_text_atomically(options.out / "thermo.csv", thermo_csv(progress, engine.size())); };
  const auto save_checkpoint = [&] {
    write_time_series();
    write_checkpoint(checkpoint, c.parameters, progress, engine, sampler);
  };

  const SignalGuard signals;
  // On a signal: a checkpoint that the same command resumes from (in the post-processing,
  // one of phase 2 that resumes straight to it), and the message onset and sweep look for.
  const auto stop_on_signal = [&] {
    if (g_signal == 0) return;
    save_checkpoint();
    throw RuntimeFailure(fmt::format("interrupted by signal {} {} at {} collisions; checkpoint written to {}: run the "
                                     "same command to resume", static_cast<int>(g_signal),
                                     progress.phase == 2 ? "in the post-processing" : "in the event loop",
                                     engine.tally().pair_collisions, checkpoint.string()));
  };
  auto phase_length = [&](int phase) { return phase == 0 ? c.particles.warmup : c.particles.sample; };
  const auto run_start = Clock::now();
  auto last_checkpoint = run_start, last_report = run_start;
  while (progress.phase < 2) {
    const RunLength length = phase_length(progress.phase);
    const bool by_time = length.unit == RunLength::Unit::time;
    const auto target_collisions = progress.phase_start_collisions + phase_collisions(length, engine.size());
    const double target_time = progress.phase_start_time + length.value;
    const bool sampling = progress.phase == 1;
    // A phase in time ends with the snapshots and rows due before its end taken.
    auto finished = [&] {
      return by_time ? engine.next_event_time() > target_time && progress.next_log > target_time &&
                           !(sampling && progress.next_snapshot <= target_time)
                     : engine.tally().pair_collisions >= target_collisions;
    };
    while (!finished()) {
      const auto chunk_start = Clock::now();
      for (int k = 0; k < 4096 && !finished(); ++k) {
        if (engine.next_event_time() > progress.next_log) {
          progress.log.push_back(log_row(engine, progress.next_log, progress.phase));
          progress.next_log = static_cast<double>(progress.log.size()) * log_step;
        } else if (sampling && engine.next_event_time() > progress.next_snapshot) {
          const auto snapshot_start = Clock::now();
          sampler.add(engine, progress.next_snapshot);
          const int every = c.particles.configuration_every;
          if (every > 0 && sampler.snapshots() % every == 0)
            write_configuration_file(options.out / "configurations" / fmt::format("frame-{:07d}.h5", sampler.snapshots()),
                                     configuration_at(engine, progress.next_snapshot, c.parameters));
          progress.next_snapshot += interval;
          progress.sampling_seconds += std::chrono::duration<double>(Clock::now() - snapshot_start).count();
        } else {
          engine.step();
        }
      }
      const auto now = Clock::now();
      progress.loop_seconds += std::chrono::duration<double>(now - chunk_start).count();
      stop_on_signal();
      if (c.particles.checkpoint_interval > 0 &&
          std::chrono::duration<double>(now - last_checkpoint).count() >= c.particles.checkpoint_interval) {
        save_checkpoint();
        last_checkpoint = Clock::now();
      }
      if (options.progress && std::chrono::duration<double>(now - run_start).count() > 3.0 &&
          std::chrono::duration<double>(now - last_report).count() > 5.0) {
        const double done = by_time ? (engine.time() - progress.phase_start_time) / std::max(length.value, 1e-300)
                                    : double(engine.tally().pair_collisions - progress.phase_start_collisions) /
                                          std::max<double>(1, target_collisions - progress.phase_start_collisions);
        const double rate = engine.tally().pair_collisions / std::max(progress.loop_seconds, 1e-9);
        const double elapsed = std::chrono::duration<double>(now - run_start).count();
        fmt::print(stderr, "zerog simulate: {} {:5.1f}% | {} collisions | {:.3g} collisions/s | t = {:.6g} tau | ETA {:.0f} s\n",
                   phase_name(progress.phase), 100 * done, engine.tally().pair_collisions, rate, engine.time(),
                   done > 0 ? elapsed * (1 - done) / done : 0.0);
        last_report = now;
      }
    }
    // Where --extend picks the sample up again: before the state is brought to the phase's
    // end, so that the extended run goes on exactly as a run with the longer sample would.
    if (progress.phase == 1 && options.keep_final_state)
      write_checkpoint(final_state, c.parameters, progress, engine, sampler);
    if (by_time) engine.advance_to(target_time);
    else engine.synchronise();
    ++progress.phase;
    progress.phase_start_collisions = engine.tally().pair_collisions;
    progress.phase_start_time = engine.time();
    progress.next_snapshot = engine.time() + interval;
  }

  stop_on_signal();
  const auto N = static_cast<double>(engine.size());
  const Tally& t = engine.tally();
  const double ke_end = engine.kinetic_energy(), pe_end = engine.potential_energy();
  double energy_in = 0;
  nlohmann::json wall_collisions, wall_energy, wall_momentum;
  // The gas's momentum changes by the walls' and gravity's impulses alone (m = 1).
  const Vec momentum_end = engine.momentum();
  Vec momentum_residual = momentum_end - momentum_start;
  momentum_residual[1] += N * c.physics.gravity * engine.time();
  for (int w = 0; w < 4; ++w) {
    wall_collisions[kWallNames[w]] = t.wall_collisions[w];
    wall_energy[kWallNames[w]] = t.wall_energy_in[w];
    wall_momentum[kWallNames[w]] = t.wall_momentum_in[w];
    energy_in += t.wall_energy_in[w];
    for (int b = 0; b < kDim; ++b) momentum_residual[b] -= t.wall_momentum_in[w][b];
  }
  const double balance = (ke_end + pe_end) - (progress.kinetic_energy_start + progress.potential_energy_start) -
                         (energy_in - t.energy_loss_collisions - t.energy_loss_sidewalls);
  std::uint64_t wall_total = 0;
  for (auto n : t.wall_collisions) wall_total += n;
  nlohmann::json summary = {
      {"command", "simulate"},
      {"zerog_version", version()},
      {"parameters", c.parameters},
      {"N", engine.size()},
      {"L_sigma", c.derived.L_sigma},
      {"lambda_sigma", c.derived.lambda_sigma},
      {"packing_fraction", c.derived.packing_fraction},
      {"seed", c.particles.seed},
      {"resumed", resumed},
      {"collisions", t.pair_collisions},
      {"wall_collisions", wall_total},
      {"wall_collisions_by_wall", wall_collisions},
      {"cell_crossings", t.cell_crossings},
      {"stale_events", t.stale_events},
      {"events", t.events},
      {"sim_time", engine.time()},
      {"wall_seconds", progress.loop_seconds},
      {"collisions_per_second", t.pair_collisions / std::max(progress.loop_seconds, 1e-9)},
      {"events_per_second", t.events / std::max(progress.loop_seconds, 1e-9)},
      {"cells_per_side", engine.cells_per_side()},
      {"cell_side_sigma", engine.cell_side()},
      {"energy_in", energy_in},
      {"energy_in_by_wall", wall_energy},
      {"energy_loss_collisions", t.energy_loss_collisions},
      {"energy_loss_sidewalls", t.energy_loss_sidewalls},
      {"kinetic_energy_start", progress.kinetic_energy_start},
      {"kinetic_energy_end", ke_end},
      {"potential_energy_start", progress.potential_energy_start},
      {"potential_energy_end", pe_end},
      {"energy_budget_residual", balance},
      {"momentum_in_by_wall", wall_momentum},
      {"momentum_start", std::array{momentum_start[0], momentum_start[1]}},
      {"momentum_end", std::array{momentum_end[0], momentum_end[1]}},
      {"momentum_budget_residual", std::array{momentum_residual[0], momentum_residual[1]}},
      {"T_final", ke_end / (0.5 * kDim * N)},
      {"max_overlap", engine.max_overlap()},
      {"state_checksum", state_checksum(engine)},
  };
  summary["sample_interval"] = interval;
  summary["log_interval"] = log_step;
  if (options.extend) summary["extended_from"] = {{"sample", extended_from}};
  summary["snapshots"] = sampler.snapshots();
  summary["sampling_fraction"] = progress.sampling_seconds / std::max(progress.loop_seconds, 1e-9);
  if (sampler.snapshots() >= 2 * FieldSampler::kMinBlocks) {
    nlohmann::json field_parameters = c.parameters;
    field_parameters["sampling"] = {{"interval", interval}, {"snapshots", sampler.snapshots()}};
    const FieldResult fields = sampler.finish(interval, field_parameters, stop_on_signal);
    stop_on_signal();
    write_field_file(options.out / "fields.h5", fields.fields);
    summary.update(field_summary(fields, c.derived.lambda_sigma));
    warn_about(fields, "particles.warmup", "particles.sample");
  } else {
    fmt::print(stderr, "zerog simulate: warning: {} snapshots are too few for fields (need {}); no fields.h5\n",
               sampler.snapshots(), 2 * FieldSampler::kMinBlocks);
  }
  if (options.keep_sampler) write_sampler_file(options.out / kSamplerFile, interval, sampler);
  write_configuration_file(options.out / "configuration.h5", configuration_at(engine, engine.time(), c.parameters));
  write_time_series();
  write_json_atomically(options.out / "summary.json", summary);
  std::error_code ignored;
  fs::remove(checkpoint, ignored);
  return summary;
}

Case replica_case(const Case& c, int replica) {
  Case r = c;
  r.particles.seed = c.particles.seed + static_cast<std::uint64_t>(replica);
  r.parameters["particles"]["seed"] = r.particles.seed;
  return r;
}

fs::path replica_folder(const fs::path& out, int replica) { return out / fmt::format("replica-{}", replica); }

namespace {

bool has_replica_outputs(const fs::path& folder) {
  std::error_code ec;
  return fs::exists(folder / "summary.json", ec) && fs::exists(folder / kSamplerFile, ec);
}

}  // namespace

bool replica_finished(const fs::path& folder, const Case& replica) {
  if (!has_replica_outputs(folder)) return false;
  FieldSampler sampler(field_grid(replica));
  read_sampler_file(folder / kSamplerFile, replica.derived.N, sampler);
  return true;
}

void run_replicas(const Case& c, int replicas, const RunOptions& options, int rank, int ranks, int offset) {
  if (replicas < 1) throw InputError(fmt::format("--replicas {}: accepted 1 or more", replicas));
  prepare_output_folder(options.out, options.overwrite);
  for (int r = 0; r < replicas; ++r) {
    if ((offset + r) % ranks != rank) continue;
    const fs::path folder = replica_folder(options.out, r);
    if (!options.overwrite && replica_finished(folder, replica_case(c, r))) {
      if (resume_key(read_json(folder / "summary.json")["parameters"]) != resume_key(replica_case(c, r).parameters))
        throw InputError(fmt::format("--out {}: holds a run of a different case; use another folder or --overwrite "
                                     "to start afresh", folder.string()));
      continue;
    }
    RunOptions o = options;
    o.out = folder;
    o.keep_sampler = true;
    std::error_code ec;
    o.overwrite = options.overwrite || fs::exists(folder / "summary.json", ec);  // finished without its sampler: redo
    if (options.progress) fmt::print(stderr, "zerog simulate: replica {} of {} (seed {})\n", r, replicas, c.particles.seed + r);
    run_simulation(replica_case(c, r), o);
  }
}

nlohmann::json combine_replicas(const Case& c, int replicas, const RunOptions& options) {
  std::vector<FieldSampler> samplers;
  nlohmann::json per_replica = nlohmann::json::array();
  double interval = 0, wall_seconds = 0;
  std::uint64_t collisions = 0;
  nlohmann::json N;
  for (int r = 0; r < replicas; ++r) {
    const fs::path folder = replica_folder(options.out, r);
    if (!has_replica_outputs(folder))
      throw RuntimeFailure(fmt::format("replica {} is not finished ({}): run the same command to finish it", r, folder.string()));
    const auto s = read_json(folder / "summary.json");
    samplers.emplace_back(field_grid(c));
    const double replica_interval = read_sampler_file(folder / kSamplerFile, c.derived.N, samplers.back());
    if (r > 0 && replica_interval != interval)
      throw RuntimeFailure(fmt::format("replica {} was sampled at another interval than replica 0", r));
    interval = replica_interval;
    N = s["N"];
    collisions += s["collisions"].get<std::uint64_t>();
    wall_seconds += s["wall_seconds"].get<double>();
    // The replica's own figures, from its sampler (so that they follow the present definitions).
    const FieldResult own = samplers.back().finish(replica_interval, nlohmann::json::object());
    nlohmann::json entry = {{"replica", r}, {"seed", s["seed"]}, {"collisions", s["collisions"]},
                            {"sim_time", s["sim_time"]}, {"wall_seconds", s["wall_seconds"]},
                            {"u_max", own.u_max}, {"u_max_err", own.u_max_err},
                            {"amplitudes", amplitudes_json(own.amplitudes)}, {"n_cells", own.cells.size()},
                            {"steady_state", own.steady_state}, {"error_bars_reliable", own.error_bars_reliable}};
    per_replica.push_back(entry);
  }
  std::vector<const FieldSampler*> runs;
  for (const auto& sampler : samplers) runs.push_back(&sampler);
  nlohmann::json field_parameters = c.parameters;
  field_parameters["sampling"] = {{"interval", interval}, {"replicas", replicas}};
  const FieldResult fields = FieldSampler::finish(runs, interval, field_parameters);
  // The replicas are independent: the spread of their amplitudes, divided by sqrt(K), is a
  // second estimate of the combined error bar, beside the jackknife's.
  nlohmann::json spread = nlohmann::json::array();
  for (std::size_t a = 0; a < fields.amplitudes.size(); ++a) {
    std::vector<double> values;
    for (const auto& entry : per_replica) values.push_back(entry["amplitudes"][a]["value"].get<double>());
    double mean = 0, variance = 0;
    for (double v : values) mean += v / values.size();
    for (double v : values) variance += (v - mean) * (v - mean);
    const double error = values.size() > 1 ? std::sqrt(variance / (values.size() - 1) / values.size()) : std::nan("");
    spread.push_back({{"name", fields.amplitudes[a].name}, {"mean_of_replicas", mean}, {"error_from_spread", error},
                      {"jackknife_error", fields.amplitudes[a].error}});
  }
  nlohmann::json summary = {{"command", "simulate"}, {"zerog_version", version()}, {"parameters", c.parameters},
                            {"replicas", replicas}, {"N", N},
                            {"L_sigma", c.derived.L_sigma}, {"lambda_sigma", c.derived.lambda_sigma},
                            {"packing_fraction", c.derived.packing_fraction}, {"seed", c.particles.seed},
                            {"collisions", collisions}, {"wall_seconds", wall_seconds},
                            {"collisions_per_second", collisions / std::max(wall_seconds, 1e-9)},
                            {"sample_interval", interval}, {"snapshots", fields.snapshots},
                            {"replica_runs", per_replica}, {"amplitude_spread", spread}};
  summary.update(field_summary(fields, c.derived.lambda_sigma));
  warn_about(fields, "particles.warmup", "particles.sample");
  write_field_file(options.out / "fields.h5", fields.fields);
  write_json_atomically(options.out / "summary.json", summary);
  return summary;
}

}  // namespace zerog::particles
