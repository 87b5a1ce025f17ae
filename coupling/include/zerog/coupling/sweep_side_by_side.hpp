#pragma once
// A particle sweep and a continuum sweep of the same grid side by side (zerog compare
// SWEEP_DIR CONTINUUM_SWEEP_DIR): per box, alpha and pattern the particles' amplitude
// curve (replicas averaged, with its error and the fits' verdict of zerog sweep) beside
// the continuum's along its followed branch, their ratio, the pattern each side's strongest
// roll pattern and its sense, and each column's onset: the particles' verdict and threshold,
// the continuum's crossings of the leading growth rate through zero and branch ends.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace zerog::coupling {

/// Reads both folders' aggregates (sweep.json, continuum_sweep.json) and every continuum
/// point's parameters against the particle point's; InputError if the two are not of the
/// same physics at a shared point (naming the keys), or share no point.
nlohmann::json compare_sweep_with_continuum(const std::filesystem::path& sweep, const std::filesystem::path& continuum);

/// report.md of that comparison.
std::string side_by_side_report(const nlohmann::json& comparison);

}  // namespace zerog::coupling
