// Fetching the Red Eclipse player actors: `apt-get download redeclipse-data`, then extracting only
// data/actors/player from the .deb. Child processes are polled so progress and Ctrl-C work.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <filesystem>
#include <memory>
#include <thread>

#include "demea/error.hpp"
#include "demea/generators.hpp"

extern char** environ;

namespace demea {

namespace fs = std::filesystem;

namespace {

const char* kPackage = "redeclipse-data";
const char* kActorsInPackage = "usr/share/games/redeclipse/data/actors/player";

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs `sh -c command` in `dir`, calling poll() every 200 ms; poll returning false kills the child
// and throws Cancelled. Throws demea::Error(dir, ...) when the command fails.
void run_shell(const std::string& dir, const std::string& command, const std::function<bool()>& poll) {
  const std::string script = "cd " + shell_quote(dir) + " && " + command;
  const char* argv[] = {"/bin/sh", "-c", script.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0)
    throw Error(dir, "cannot start /bin/sh");
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0) throw Error(dir, "lost the child process of: " + command);
    if (!poll()) {
      kill(pid, SIGTERM);
      waitpid(pid, &status, 0);
      throw Cancelled();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(dir, "command failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                         "): " + command);
}

std::string read_command(const std::string& command) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return {};
  std::string out;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof buffer, pipe.get())) out.append(buffer, n);
  return out;
}

// The package size apt expects, for the progress bar; 0 when apt-cache does not say.
long long package_size() {
  const std::string info = read_command(std::string("apt-cache show --no-all-versions ") + kPackage + " 2>/dev/null");
  const size_t at = info.find("\nSize: ");
  return at == std::string::npos ? 0 : std::atoll(info.c_str() + at + 7);
}

fs::path find_deb(const fs::path& dir) {
  std::vector<fs::path> debs;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().filename().string().rfind(std::string(kPackage) + "_", 0) == 0 &&
        entry.path().extension() == ".deb")
      debs.push_back(entry.path());
  std::sort(debs.begin(), debs.end());
  return debs.empty() ? fs::path() : debs.back();
}

long long downloaded_bytes(const fs::path& dir) {
  long long total = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (it->is_regular_file(ec) && it->path().filename().string().find(kPackage) != std::string::npos)
      total += static_cast<long long>(it->file_size(ec));
  }
  return total;
}

}  // namespace

std::string fetch_redeclipse_actors(const std::string& download_dir, const Progress& progress) {
  std::error_code ec;
  fs::create_directories(download_dir, ec);
  if (ec) throw Error(download_dir, "cannot create folder: " + ec.message());
  const fs::path actors = fs::path(download_dir) / kActorsInPackage;
  if (fs::exists(actors / "male" / "RE_Player_male.iqm")) return actors.string();

  fs::path deb = find_deb(download_dir);
  if (deb.empty()) {
    const long long expected = package_size();
    run_shell(download_dir, std::string("apt-get download ") + kPackage + " >apt-get.log 2>&1", [&] {
      return progress.update(downloaded_bytes(download_dir), expected, "downloading " + std::string(kPackage));
    });
    deb = find_deb(download_dir);
    if (deb.empty()) throw Error(download_dir, "apt-get download left no " + std::string(kPackage) + " .deb");
  }
  const auto started = std::chrono::steady_clock::now();
  run_shell(download_dir,
            "dpkg-deb --fsys-tarfile " + shell_quote(deb.string()) + " | tar -x --wildcards '*actors/player*'",
            [&] {
              const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
              return progress.update(0, 0, "extracting actors (" + std::to_string(static_cast<int>(s)) + " s)");
            });
  if (!fs::exists(actors / "male" / "RE_Player_male.iqm"))
    throw Error(deb.string(), "package has no " + std::string(kActorsInPackage) + "/male/RE_Player_male.iqm");
  return actors.string();
}

}  // namespace demea
