// atomic_file.cpp: POSIX fsync/rename/kill behind atomic_file.hpp.
#include "atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io_error.hpp"

namespace spoutflow {

namespace fs = std::filesystem;

namespace {

constexpr const char* tmp_marker = ".tmp.";

// The folder holding `path`, "." for a bare file name.
std::string folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// The pid of `<stem>.<h5|xdmf|json|csv>.tmp.<pid>`, or 0 when the name is not spoutflow's.
pid_t temporary_pid(const std::string& name) {
  const std::size_t at = name.rfind(tmp_marker);
  if (at == std::string::npos) return 0;
  const std::string digits = name.substr(at + std::strlen(tmp_marker));
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  const std::string stem = name.substr(0, at);
  bool ours = false;
  for (const char* ext : {".h5", ".xdmf", ".json", ".csv"}) {
    const std::size_t n = std::strlen(ext);
    ours = ours || (stem.size() > n && stem.compare(stem.size() - n, n, ext) == 0);
  }
  return ours ? pid_t(std::stol(digits)) : 0;
}

}  // namespace

std::string temporary_name(const std::string& path) { return path + tmp_marker + std::to_string(::getpid()); }

void sync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": cannot open to sync it to disk: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && !(err == EINVAL && fs::is_directory(path)))
    throw IoError(path + ": cannot sync to disk (the data may not be stored): " + std::strerror(err));
}

void replace_durably(const std::string& tmp, const std::string& path) {
  try {
    sync_path(tmp);
  } catch (const IoError&) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw IoError(path + ": cannot replace: " + why);
  }
  sync_path(folder_of(path));
}

std::vector<std::string> remove_stale_temporaries(const std::string& dir) {
  std::vector<fs::path> stale;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const pid_t pid = temporary_pid(it->path().filename().string());
    std::error_code type_ec;
    if (pid <= 0 || !it->is_regular_file(type_ec)) continue;
    // ESRCH: no such process. EPERM means it exists (another user's): keep its file.
    if (::kill(pid, 0) != 0 && errno == ESRCH) stale.push_back(it->path());
  }
  std::vector<std::string> removed;
  for (const fs::path& p : stale) {
    std::error_code rm_ec;
    if (fs::remove(p, rm_ec)) removed.push_back(p.string());
  }
  return removed;
}

}  // namespace spoutflow
