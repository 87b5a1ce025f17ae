#pragma once
// Whether a finished or partial result may stand for a requested one: the parameters that
// decide its numbers must be equal, key by key (compared on the resolved case, never on a
// folder's name).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace zerog {

/// The parameters that decide a particle run's numbers: a case's `parameters` without how
/// often it checkpoints and without the continuum's settings, which the particles ignore.
nlohmann::json particle_run_identity(nlohmann::json parameters);

/// Each dotted key in which `found` and `requested` differ, as "KEY = X here, Y requested"
/// ("absent" for a key only one of them has); empty when they are equal.
std::vector<std::string> parameter_differences(const nlohmann::json& found, const nlohmann::json& requested);

}  // namespace zerog
