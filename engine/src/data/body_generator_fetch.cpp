// Fetching the Red Eclipse player actors: `apt-get download redeclipse-data`, then extracting only
// data/actors/player from the .deb. Child processes are polled so progress and Ctrl-C work.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "child_process.hpp"
#include "demea/core/error.hpp"
#include "demea/data/generators.hpp"

namespace demea {

namespace fs = std::filesystem;

using detail::read_command;
using detail::run_shell;
using detail::shell_quote;

namespace {

const char* kPackage = "redeclipse-data";
const char* kActorsInPackage = "usr/share/games/redeclipse/data/actors/player";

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
