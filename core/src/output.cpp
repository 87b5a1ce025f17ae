#include "zerog/core/output.hpp"

#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <unistd.h>

#include "zerog/core/errors.hpp"

namespace zerog {
namespace fs = std::filesystem;

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  const fs::path temporary = path.parent_path() /
                             fmt::format(".{}.partial.{}", path.filename().string(), ::getpid());
  try {
    write(temporary);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw RuntimeFailure(fmt::format("{}: cannot write ({})", path.string(), ec.message()));
  }
}

void write_text_atomically(const fs::path& path, std::string_view text) {
  write_atomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) throw RuntimeFailure(fmt::format("{}: cannot write", path.string()));
  });
}

void write_json_atomically(const fs::path& path, const nlohmann::json& value) {
  write_text_atomically(path, value.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot read", path.string()));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not valid JSON ({})", path.string(), e.what()));
  }
}

void prepare_output_folder(const fs::path& folder, bool overwrite) {
  std::error_code ec;
  if (fs::exists(folder / "summary.json", ec) && !overwrite)
    throw InputError(fmt::format("--out {}: holds a finished run (summary.json); choose another "
                                 "folder or pass --overwrite", folder.string()));
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))
    throw InputError(fmt::format("--out {}: exists and is not a folder", folder.string()));
  fs::create_directories(folder, ec);
  if (ec) throw InputError(fmt::format("--out {}: cannot create ({})", folder.string(), ec.message()));
}

}  // namespace zerog
