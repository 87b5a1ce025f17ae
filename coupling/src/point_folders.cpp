#include "point_folders.hpp"

#include <fmt/format.h>

#include "zerog/core/errors.hpp"
#include "zerog/core/output.hpp"
#include "zerog/core/run_identity.hpp"

namespace zerog::coupling {
namespace fs = std::filesystem;

constexpr const char* kPointRecord = "point.json";

PointFolders::PointFolders(std::string command, fs::path out, bool rerun_changed)
    : command_(std::move(command)), out_(std::move(out)), rerun_changed_(rerun_changed) {}

nlohmann::json PointFolders::recorded_identity(const fs::path& folder) {
  std::error_code ec;
  for (const char* file : {kPointRecord, "summary.json", kFailedRecord}) {
    if (!fs::exists(folder / file, ec)) continue;
    try {
      const auto j = read_json(folder / file);
      if (j.contains("parameters")) return particle_run_identity(j["parameters"]);
    } catch (const InputError&) {
    }
    return {{"record", fmt::format("{} unreadable", file)}};
  }
  return nullptr;
}

bool PointFolders::take(const fs::path& folder, const std::string& label, const nlohmann::json& found,
                        const nlohmann::json& parameters) {
  const auto differences =
      found.is_null() ? std::vector<std::string>{} : parameter_differences(found, particle_run_identity(parameters));
  std::error_code ec;
  if (!differences.empty()) {
    std::string what = differences.front();
    for (std::size_t k = 1; k < differences.size(); ++k) what += "; " + differences[k];
    if (!rerun_changed_) {
      refused_.push_back(fmt::format("{} ({})", label, what));
      return false;
    }
    fmt::print(stderr, "zerog {}: {} was made for another case ({}): rerunning it\n", command_, label, what);
    fs::remove_all(folder, ec);
    if (ec) throw RuntimeFailure(fmt::format("{}: cannot remove ({})", folder.string(), ec.message()));
  }
  fs::create_directories(folder, ec);
  if (ec) throw RuntimeFailure(fmt::format("{}: cannot create ({})", folder.string(), ec.message()));
  write_json_atomically(folder / kPointRecord, {{"point", label}, {"parameters", parameters}});
  return true;
}

void PointFolders::finish() const {
  if (refused_.empty()) return;
  std::string list = refused_.front();
  for (std::size_t k = 1; k < refused_.size(); ++k) list += "\n  " + refused_[k];
  throw InputError(fmt::format("--out {}: {} of its points were made for another case than the one asked:\n  {}\n"
                               "pass --rerun-changed to rerun those points, or choose another --out",
                               out_.string(), refused_.size(), list));
}

}  // namespace zerog::coupling
