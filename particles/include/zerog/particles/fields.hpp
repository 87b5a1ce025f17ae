#pragma once
// Hydrodynamic fields from particle snapshots, on the bins of a FieldGrid.
//
// Each snapshot adds, per bin, the raw velocity moments up to fourth order (count, v_i,
// v_i v_j, v_i v_j v_k, |v|^4), from which the fields follow exactly: n, u (mass
// weighted), T = (m/2)<|v-u|^2>, the kinetic pressure tensor, the heat flux and the local
// Sonine coefficient a2. Snapshots are summed into mini-blocks, merged pairwise when the
// store is full; at the end the block length is set from the measured correlation time
// and every field and diagnostic gets a jackknife standard error over blocks.
// Reflection-symmetrised fields come from symmetrising the moments (each with its
// parity), beside the raw ones.
#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <vector>

#include "zerog/core/field_file.hpp"
#include "zerog/core/flow_diagnostics.hpp"
#include "zerog/particles/vector.hpp"

namespace zerog::particles {

class Engine;

struct FieldResult {
  FieldSet fields;
  /// The largest integrated autocorrelation time (tau) of the box-scale observables:
  /// kinetic energy, left/right and bottom/top imbalances of the number of disks and of
  /// the kinetic energy, and the two box-scale shear flows.
  double correlation_time = 0;
  int snapshots = 0, blocks = 0, snapshots_per_block = 0;
  bool error_bars_reliable = false;  ///< at least kMinBlocks blocks of two correlation times
  bool steady_state = false;         ///< the two halves of the run (of every run) agree within error
  double u_max = 0, u_max_err = 0;
  double mean_abs_vorticity = 0, mean_abs_vorticity_err = 0;
  double T_min = 0, T_max = 0;
  std::vector<ConvectionCell> cells;
  std::vector<FlowCentre> flow_centres;
  std::vector<PatternAmplitude> amplitudes;  ///< of flow_patterns(), with jackknife errors
};

class FieldSampler {
 public:
  static constexpr int kMoments = 11;
  static constexpr int kMinBlocks = 16;

  FieldSampler(const FieldGrid& grid, int max_blocks = 256);

  /// A snapshot of the engine at time t (no event between its current time and t).
  void add(const Engine& engine, double t);
  /// A snapshot of given disks (tests, other sources).
  void add(const std::vector<Vec>& positions, const std::vector<Vec>& velocities);

  int snapshots() const { return snapshots_; }
  /// `poll`, if given, is called before each estimate and may throw to abandon the work
  /// (run_simulation stops there on a signal).
  FieldResult finish(double interval, const nlohmann::json& parameters, const std::function<void()>& poll = {}) const;
  /// Fields of independent runs of one case (replicas, each sampled at `interval`): every
  /// run is cut into its own blocks as `finish` does, and the jackknife runs over the
  /// blocks of all; steady and reliable only if every run is.
  static FieldResult finish(const std::vector<const FieldSampler*>& runs, double interval,
                            const nlohmann::json& parameters, const std::function<void()>& poll = {});

  void save(std::ostream& out) const;
  /// Reads what `save` wrote for a sampler of the same grid whose snapshots each counted
  /// `disks` disks; validates every count, length and sum against those and throws
  /// DamagedCheckpoint on the first fault (nothing allocated beyond what the stream holds).
  void load(std::istream& in, std::int64_t disks);

 private:
  struct RunBlocks {
    std::vector<std::vector<double>> sums;  ///< moment sums of each block
    std::vector<double> snapshots;          ///< snapshots in each block
    double correlation_time = 0;
    int snapshots_per_block = 0;
    bool reliable = false, steady = false;
  };
  RunBlocks blocks(double interval) const;
  void accumulate(const Vec& r, const Vec& v);
  void close_snapshot();

  FieldGrid grid_;
  int max_blocks_;
  std::vector<double> current_;  // moments of the mini-block being filled
  std::vector<double> blocks_;   // completed mini-blocks, kMoments * cells each
  int blocks_done_ = 0, per_block_ = 1, in_current_ = 0, snapshots_ = 0;
  static constexpr int kObservables = 6;
  std::array<double, kObservables> observables_{};  // of the snapshot being taken
  std::vector<double> series_;                        // kObservables values a snapshot
};

}  // namespace zerog::particles
