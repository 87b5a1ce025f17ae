#pragma once
// Output that a crash or kill can never leave half-written: every file goes to a
// temporary name in the same folder and is renamed over the final name when complete.
#include <filesystem>
#include <functional>
#include <string_view>

#include <nlohmann/json.hpp>

namespace zerog {

/// Calls `write(temporary_path)`, then renames the temporary file to `path`. If `write`
/// throws, the temporary file is removed and `path` is left as it was.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path&)>& write);

void write_text_atomically(const std::filesystem::path& path, std::string_view text);

/// Pretty-printed JSON (non-finite numbers become null, as JSON has no NaN).
void write_json_atomically(const std::filesystem::path& path, const nlohmann::json& value);

nlohmann::json read_json(const std::filesystem::path& path);

/// Prepares an output folder. A folder that holds a finished run (summary.json) is only
/// reused with `overwrite`; otherwise InputError names it.
void prepare_output_folder(const std::filesystem::path& folder, bool overwrite);

}  // namespace zerog
