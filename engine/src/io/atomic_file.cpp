#include "demea/io/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "demea/core/error.hpp"

namespace demea {
namespace {

namespace fs = std::filesystem;

std::string temporary_prefix(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / ("." + p.filename().string() + ".tmp-")).string();
}

bool process_runs(long pid) { return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM; }

std::string reason(int error) { return error != 0 ? std::strerror(error) : "unknown error"; }

}  // namespace

std::string atomic_temporary_path(const std::string& path) {
  return temporary_prefix(path) + std::to_string(::getpid());
}

void remove_stale_temporaries(const std::string& path) {
  const fs::path p(path);
  const std::string prefix = "." + p.filename().string() + ".tmp-";
  std::error_code ec;
  const fs::path folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const long pid = std::stol(digits);
    if (pid != ::getpid() && process_runs(pid)) continue;  // another writer's, still at work
    std::error_code ignored;
    fs::remove(it->path(), ignored);
  }
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  remove_stale_temporaries(path);
  const std::string temporary = atomic_temporary_path(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path, "cannot write here (" + reason(errno) + ")");
    errno = 0;
    try {
      write(out);
    } catch (...) {
      out.close();
      std::remove(temporary.c_str());
      throw;
    }
    int error = errno;  // of the write that failed, if one did
    if (out) {
      errno = 0;
      out.flush();
      if (out) out.close();
      error = errno;
    }
    if (!out) {
      out.close();
      std::remove(temporary.c_str());
      throw Error(path, "write failed (" + reason(error) + "); the previous file, if any, is unchanged");
    }
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) {
    std::remove(temporary.c_str());
    throw Error(path, "cannot replace file: " + ec.message());
  }
}

}  // namespace demea
