#pragma once
// Particle fields against a continuum state on the same bins, by region: the bulk (bins more
// than one mean free path, at most a quarter of the box, from every wall) and the layer of
// bins along each wall. T and n as relative differences (particle - continuum) / continuum
// with the particle standard error; the flow (u_x, u_y and (P_yy - P_xx) / p, which vanish in
// places) as absolute values side by side; and the convective structure (cells, flow centres,
// sense of rotation, u_max) of both.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "zerog/core/field_file.hpp"

namespace zerog::coupling {

struct RegionDifference {
  std::string region;  ///< "bulk", "left", "right", "bottom", "top"
  int bins = 0;
  double mean = 0, error = 0;  ///< mean relative difference and its standard error
  double max_abs = 0;          ///< largest |relative difference| of a bin in the region
};

struct FieldComparison {
  std::string field;
  std::vector<RegionDifference> regions;
};

/// Compares `fields` (T, n) of a particle run with a continuum state on the same grid.
/// Throws InputError if the grids or boxes differ or a field is missing.
std::vector<FieldComparison> compare_fields(const FieldSet& particles, const FieldSet& continuum,
                                            const std::vector<std::string>& fields = {"T", "n"});

nlohmann::json to_json(const std::vector<FieldComparison>& comparisons);

struct FlowRegion {
  std::string region;
  int bins = 0;
  double particles = 0, particles_error = 0;  ///< mean over the region's bins, its standard error
  double continuum = 0;                       ///< mean over the same bins
  double particles_rms = 0, continuum_rms = 0, difference_rms = 0;
  double noise_rms = 0;  ///< rms of the particle standard errors: the rms difference that noise alone gives
};

struct FlowFieldComparison {
  std::string field;  ///< "u_x", "u_y", "normal_stress_difference" ((P_yy - P_xx) / p)
  std::vector<FlowRegion> regions;
};

/// The flow fields of a particle run against a continuum flow on the same bins (flow_bins.h5).
std::vector<FlowFieldComparison> compare_flow_fields(const FieldSet& particles, const FieldSet& continuum);

nlohmann::json to_json(const std::vector<FlowFieldComparison>& comparisons);

/// The convective structure side by side, from the particle run's summary.json and the
/// continuum flow's summary.json ("bins": its diagnostics on the particle bins): u_max,
/// cells, flow centres, and the sense of rotation of the lower-left cell (+1 counter-
/// clockwise) on both sides from one definition: the sign of the amplitude of the pattern
/// the particles resolve best (`sense_pattern`; none below two standard errors).
nlohmann::json flow_structure(const nlohmann::json& particle_summary, const nlohmann::json& flow_summary);

/// A Markdown report stating, with numbers, where the two agree within error and where not;
/// `flow` and `structure` (null for a base state) add the flow's sections.
std::string markdown_report(const std::vector<FieldComparison>& comparisons, const nlohmann::json& context,
                            const nlohmann::json& flow = nullptr, const nlohmann::json& structure = nullptr);

}  // namespace zerog::coupling
