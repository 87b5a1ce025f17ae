#include "zerog/core/run_identity.hpp"

#include <fmt/format.h>

namespace zerog {
namespace {

void differences(const nlohmann::json& found, const nlohmann::json& requested, const std::string& key,
                 std::vector<std::string>& out) {
  if (found.is_object() && requested.is_object()) {
    for (const auto& [name, value] : found.items())
      differences(value, requested.contains(name) ? requested[name] : nlohmann::json(), key.empty() ? name : key + "." + name, out);
    for (const auto& [name, value] : requested.items())
      if (!found.contains(name)) differences(nlohmann::json(), value, key.empty() ? name : key + "." + name, out);
    return;
  }
  if (found == requested) return;
  auto text = [](const nlohmann::json& v) { return v.is_null() ? std::string("absent") : v.dump(); };
  out.push_back(fmt::format("{} = {} here, {} requested", key, text(found), text(requested)));
}

}  // namespace

nlohmann::json particle_run_identity(nlohmann::json parameters) {
  if (parameters.contains("particles") && parameters["particles"].is_object()) parameters["particles"].erase("checkpoint_interval");
  parameters.erase("continuum");
  return parameters;
}

std::vector<std::string> parameter_differences(const nlohmann::json& found, const nlohmann::json& requested) {
  std::vector<std::string> out;
  differences(found, requested, "", out);
  return out;
}

}  // namespace zerog
