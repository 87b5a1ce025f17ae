#pragma once
// The point folders of onset and sweep hold only results of the cases asked for: each
// folder records its resolved case (point.json); a folder made for another case is refused
// (one InputError naming every such point and what differs) or, when the user asks, cleared
// to be rerun. Compared on the resolved case, never on the folder's name.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace zerog::coupling {

/// A point folder's record of a run that failed (its failure and case), for onset and both sweeps.
inline constexpr const char* kFailedRecord = "failed.json";

class PointFolders {
 public:
  /// `command` names the messages ("onset", "sweep"); with `rerun_changed`, folders of other
  /// cases are cleared instead of refused.
  PointFolders(std::string command, std::filesystem::path out, bool rerun_changed);

  /// The particle-run identity a folder was made for: its record (point.json), else, for
  /// folders older than the record, its summary's or its failure's; null if it holds none,
  /// and a marker that matches no case if the file is unreadable.
  static nlohmann::json recorded_identity(const std::filesystem::path& folder);

  /// Takes the folder of a point whose resolved case has `parameters`: kept if `found` (the
  /// identity it was made for, null if none) is the same, otherwise refused or cleared; then
  /// recorded. Returns false if it was refused.
  bool take(const std::filesystem::path& folder, const std::string& label, const nlohmann::json& found,
            const nlohmann::json& parameters);

  /// InputError listing the refused points, if any.
  void finish() const;

 private:
  std::string command_;
  std::filesystem::path out_;
  bool rerun_changed_;
  std::vector<std::string> refused_;
};

}  // namespace zerog::coupling
