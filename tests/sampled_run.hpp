#pragma once
// Sampling an engine in a test: the run, the lookup of a field by name, and the mean of
// independent samples with its standard error.
#include <cmath>
#include <vector>

#include "zerog/particles/engine.hpp"
#include "zerog/particles/fields.hpp"

namespace zerog::particles::testing {

/// Runs an engine and samples it every `interval` for `snapshots` snapshots.
inline FieldResult sample_run(Engine& engine, const FieldGrid& grid, double interval, int snapshots) {
  FieldSampler sampler(grid);
  double next = engine.time() + interval;
  while (sampler.snapshots() < snapshots) {
    if (engine.next_event_time() > next) sampler.add(engine, next), next += interval;
    else engine.step();
  }
  return sampler.finish(interval, nlohmann::json::object());
}

inline const Field& field(const FieldResult& r, const char* name) { return *r.fields.find(name); }

struct MeanError {
  double mean = 0, error = 0;
};
/// The mean of independent samples and its standard error.
inline MeanError mean_and_error(const std::vector<double>& x) {
  double m = 0, v = 0;
  for (double y : x) m += y;
  m /= static_cast<double>(x.size());
  for (double y : x) v += (y - m) * (y - m);
  return {m, std::sqrt(v / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()))};
}

}  // namespace zerog::particles::testing
