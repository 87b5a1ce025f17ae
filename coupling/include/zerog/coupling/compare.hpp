#pragma once
// Particle fields against a continuum state on the same bins: for each field, the relative
// difference (particle - continuum) / continuum with the particle standard error, averaged
// over the bulk (bins more than one mean free path, at most a quarter of the box, from
// every wall) and over the layer of bins along each wall.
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

/// A Markdown report stating, with numbers, where the two agree within error and where not.
std::string markdown_report(const std::vector<FieldComparison>& comparisons, const nlohmann::json& context);

}  // namespace zerog::coupling
