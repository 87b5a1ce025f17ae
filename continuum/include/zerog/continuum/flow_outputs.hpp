#pragma once
// The outputs of one steady flow, as zerog flow writes them and every point of a continuum
// sweep does: flow.h5 (the fields on the cells), flow_bins.h5 (on particles.grid) and
// summary.json (the diagnostics on both, the solver's counts, the case).
#include <filesystem>

#include <nlohmann/json.hpp>

#include "zerog/continuum/flow.hpp"

namespace zerog::continuum {

/// The series of flow.h5 that holds the solver's unknowns exactly (FlowGrid layout).
inline constexpr const char* kFlowUnknownsSeries = "unknowns";

/// Writes the three files into `out` (each atomically) and returns the summary; `start`
/// says where Newton started (null: the solver's own starts). Serial: call on one rank.
nlohmann::json write_flow_outputs(const std::filesystem::path& out, const FlowProblem& p, const Case& c,
                                  const FlowGrid& g, const FlowSolution& solution, const nlohmann::json& start);

}  // namespace zerog::continuum
