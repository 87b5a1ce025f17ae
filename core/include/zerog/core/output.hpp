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

/// Writes `bytes` to `file` (not atomically: for the temporary of write_atomically);
/// RuntimeFailure naming `named` and the system's reason (a full disk, ...) if it cannot.
void write_bytes(const std::filesystem::path& file, std::string_view bytes, const std::filesystem::path& named);

/// Pretty-printed JSON (non-finite numbers become null, as JSON has no NaN).
void write_json_atomically(const std::filesystem::path& path, const nlohmann::json& value);

nlohmann::json read_json(const std::filesystem::path& path);

/// Prepares an output folder. A folder that holds a finished run (summary.json) is only
/// reused with `overwrite`; otherwise InputError names it.
void prepare_output_folder(const std::filesystem::path& folder, bool overwrite);

/// Claims `folder` (created if needed) for this process until it exits: one zerog command
/// per folder. A folder claimed by a running process gives InputError naming that process.
/// The claim is an advisory lock (flock) on folder/.zerog.lock: it ends with the process,
/// however the process ends, so a killed run never leaves a folder blocked.
void claim_output_folder(const std::filesystem::path& folder);

/// InputError unless a file can be created in `folder` (found before a run, not after it).
void require_writable_folder(const std::filesystem::path& folder);

/// Removes what an earlier zerog command left in `folder` (its outputs, checkpoints, point
/// and replica folders, plots), so that `--overwrite` leaves nothing of the run it replaces;
/// files of other programs are kept.
void clear_previous_outputs(const std::filesystem::path& folder);

}  // namespace zerog
