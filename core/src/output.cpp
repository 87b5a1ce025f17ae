#include "zerog/core/output.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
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

void write_bytes(const fs::path& file, std::string_view bytes, const fs::path& named) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  auto fail = [&] {
    const int reason = errno;
    if (fd >= 0) ::close(fd);
    throw RuntimeFailure(fmt::format("{}: cannot write ({})", named.string(), std::strerror(reason)));
  };
  if (fd < 0) fail();
  for (std::size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail();
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const int reason = errno;
    throw RuntimeFailure(fmt::format("{}: cannot write ({})", named.string(), std::strerror(reason)));
  }
}

void write_text_atomically(const fs::path& path, std::string_view text) {
  write_atomically(path, [&](const fs::path& temporary) { write_bytes(temporary, text, path); });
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

void claim_output_folder(const fs::path& folder) {
  prepare_output_folder(folder, true);
  const fs::path lock = folder / ".zerog.lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(fmt::format("--out {}: cannot create {} ({})", folder.string(), lock.string(), std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int reason = errno;
    std::array<char, 256> holder{};
    const auto size = ::pread(fd, holder.data(), holder.size() - 1, 0);
    ::close(fd);
    std::string who(holder.data(), size > 0 ? static_cast<std::size_t>(size) : 0);
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    if (reason == EWOULDBLOCK)
      throw InputError(fmt::format("--out {}: in use by another zerog run ({}); wait for it to end or choose another "
                                   "folder", folder.string(), who.empty() ? "process unknown" : who));
    throw InputError(fmt::format("--out {}: cannot lock {} ({})", folder.string(), lock.string(), std::strerror(reason)));
  }
  // The descriptor stays open (and the lock held) until the process exits.
  std::array<char, 256> host{};
  ::gethostname(host.data(), host.size() - 1);
  const std::string who = fmt::format("pid {} on {}\n", ::getpid(), host.data());
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, who.data(), who.size(), 0) != static_cast<ssize_t>(who.size()))
    throw InputError(fmt::format("--out {}: cannot write {} ({})", folder.string(), lock.string(), std::strerror(errno)));
}

void require_writable_folder(const fs::path& folder) {
  const fs::path probe = folder / fmt::format(".zerog-write-test.{}", ::getpid());
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(fmt::format("--out {}: cannot write there ({}); choose a folder you can write to",
                                 folder.string(), std::strerror(errno)));
  ::close(fd);
  ::unlink(probe.c_str());
}

void clear_previous_outputs(const fs::path& folder) {
  static constexpr std::array<std::string_view, 26> kFiles{
      "summary.json",  "fields.h5",      "checkpoint.bin", "sampler.bin",        "failed.json",
      "continuum_sweep.json", "columns",
      "final_state.bin", "configuration.h5", "configurations", "thermo.csv",
      "onset.json",    "onset.md",       "sweep.json",     "sweep.h5",           "flow.h5",
      "flow_bins.h5",  "basestate.h5",   "basestate_bins.h5", "stability.h5",    "report.md",
      "comparison.json", "coefficients.json", "thresholds.partial.json", "plots", "points"};
  auto zerog_folder = [](const std::string& name) {  // replica-K, alphawX
    return name.rfind("replica-", 0) == 0 || name.rfind("alphaw", 0) == 0;
  };
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    const fs::path path(name);
    const std::string listed = path.extension() == ".xmf" ? path.stem().string() + ".h5" : name;  // an .h5 file's sidecar
    const bool ours = std::find(kFiles.begin(), kFiles.end(), listed) != kFiles.end() ||
                      (entry.is_directory(ec) && zerog_folder(name));
    if (!ours) continue;
    fs::remove_all(entry.path(), ec);
    if (ec) throw RuntimeFailure(fmt::format("--overwrite: cannot remove {} ({})", entry.path().string(), ec.message()));
  }
}

}  // namespace zerog
