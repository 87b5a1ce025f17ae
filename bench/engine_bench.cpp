// Reports the particle engine's speed for the configurations of the performance targets:
// pair collisions per second and events per second of the event loop, one core.
//   engine_bench [--collisions-per-particle C] [--cell-size S ...] [--storage auto|arrays|lists]
//                [--only a|b|c|d|e]
// Each configuration is warmed up before timing: 20 collisions per particle, or 300 for
// (d), which has clustered by then (its cells have shrunk from about 100 to a few sigma).
#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "zerog/core/case.hpp"
#include "zerog/core/errors.hpp"
#include "zerog/particles/engine.hpp"

namespace {
using namespace zerog;

struct Config {
  std::string key, name, toml;
  double warmup_per_particle = 20;
};

const std::vector<Config> kConfigs = {
    {"a", "large box: L = 15 lambda, phi = 1e-3, N = 14062, alpha = 0.9, alpha_w = 0.6",
     "[physics]\nL_over_lambda = 15\nalpha = 0.9\nalpha_w = 0.6\n"},
    {"b", "small box: L = 15/8 lambda, phi = 1e-3, N = 220, alpha = 0.9, alpha_w = 0.6",
     "[physics]\nL_over_lambda = 1.875\nalpha = 0.9\nalpha_w = 0.6\n"},
    {"c", "elastic periodic: phi = 0.1, N = 14400",
     "[physics]\nL_sigma = 336.28\nN = 14400\nalpha = 1\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n"},
    {"d", "clustered large box: L = 15 lambda, N = 14062, alpha = 0.55, alpha_w = 0.2, TC model (tc_time = 1e-4)",
     "[physics]\nL_over_lambda = 15\nalpha = 0.55\nalpha_w = 0.2\n[particles]\ntc_time = 1e-4\n", 300},
    {"e", "elastic periodic: phi = 0.3, N = 14400",
     "[physics]\nL_sigma = 194.16\nN = 14400\nalpha = 1\n[walls]\nx = \"periodic\"\ny = \"periodic\"\n"},
};

}  // namespace

int main(int argc, char** argv) {
  double per_particle = 100;
  std::vector<double> cell_sizes;
  std::string only, storage = "auto";
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--collisions-per-particle") && k + 1 < argc) per_particle = std::stod(argv[++k]);
    else if (!std::strcmp(argv[k], "--cell-size") && k + 1 < argc) cell_sizes.push_back(std::stod(argv[++k]));
    else if (!std::strcmp(argv[k], "--only") && k + 1 < argc) only = argv[++k];
    else if (!std::strcmp(argv[k], "--storage") && k + 1 < argc) storage = argv[++k];
    else {
      fmt::print(stderr, "usage: engine_bench [--collisions-per-particle C] [--cell-size S ...] "
                         "[--storage auto|arrays|lists] [--only a|b|c|d|e]\n");
      return 2;
    }
  }
  if (cell_sizes.empty()) cell_sizes.push_back(0.0);
  try {  // bad options exit 2 before any run
    for (double cell : cell_sizes)
      parse_case(kConfigs[0].toml, "engine_bench",
                 {{"particles.cell_size", fmt::format("{}", cell)}, {"particles.storage", storage}});
  } catch (const InputError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 2;
  }
  fmt::print("{:<3} {:>9} {:>7} {:>7} {:>12} {:>12} {:>13} {:>10} {:>9}\n", "cfg", "cell", "cells", "storage",
             "coll/s", "events/s", "events/coll", "cross/coll", "B/disk");
  for (const auto& config : kConfigs) {
    if (!only.empty() && only != config.key) continue;
    for (double cell : cell_sizes) {
      auto c = parse_case(config.toml, config.key,
                          {{"particles.cell_size", fmt::format("{}", cell)}, {"particles.storage", storage}});
      particles::Engine engine(particles::EngineSettings::from_case(c));
      const auto N = static_cast<std::uint64_t>(engine.size());
      const auto warmup = static_cast<std::uint64_t>(config.warmup_per_particle * N / 2);
      while (engine.tally().pair_collisions < warmup) engine.step();
      const auto start_tally = engine.tally();
      const auto target = start_tally.pair_collisions + static_cast<std::uint64_t>(per_particle * N / 2);
      const auto t0 = std::chrono::steady_clock::now();
      while (engine.tally().pair_collisions < target) engine.step();
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double collisions = double(engine.tally().pair_collisions - start_tally.pair_collisions);
      const double events = double(engine.tally().events - start_tally.events);
      const double crossings = double(engine.tally().cell_crossings - start_tally.cell_crossings);
      const double bytes = double(engine.memory_bytes()) / double(N);
      fmt::print("{:<3} {:9.3g} {:7} {:>7} {:12.4g} {:12.4g} {:13.3g} {:10.3g} {:9.0f}\n", config.key,
                 engine.cell_side(), engine.cells_per_side(),
                 engine.storage() == particles::CellStorage::lists ? "lists" : "arrays", collisions / seconds,
                 events / seconds,
                 events / collisions, crossings / collisions, bytes);
    }
  }
  for (const auto& config : kConfigs)
    if (only.empty() || only == config.key) fmt::print("{}: {}\n", config.key, config.name);
  return 0;
}
