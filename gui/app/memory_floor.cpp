#include "memory_floor.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <string>
#include <string_view>
#include <malloc.h>
#include <unistd.h>

namespace demea::studio {

double resident_kib() {
  std::FILE* file = std::fopen("/proc/self/statm", "r");
  if (!file) return -1;
  long size = 0, resident = 0;
  const bool read = std::fscanf(file, "%ld %ld", &size, &resident) == 2;
  std::fclose(file);
  return read ? static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1024.0 : -1;
}

double heap_in_use_kib() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.uordblks + info.hblkhd) / 1024.0;
}

ResidentByKind resident_by_kind() {
  ResidentByKind kinds;
  std::FILE* file = std::fopen("/proc/self/smaps", "r");
  if (!file) return kinds;
  char line[4096];
  double* current = nullptr;
  while (std::fgets(line, sizeof line, file)) {
    const std::string_view text(line);
    long kib = 0;
    if (std::sscanf(line, "Rss: %ld kB", &kib) == 1) {
      if (current) *current += static_cast<double>(kib);
      continue;
    }
    // A mapping's header: "start-end perms offset dev inode   [path]"; field lines start with a capital.
    if (text.empty() || !std::isxdigit(static_cast<unsigned char>(text[0])) || text.find('-') == std::string_view::npos ||
        text.find(':') < text.find(' '))
      continue;
    size_t path_at = 0;
    for (int field = 0; field < 5 && path_at != std::string_view::npos; ++field) {
      path_at = text.find(' ', path_at);
      if (path_at != std::string_view::npos) path_at = text.find_first_not_of(' ', path_at);
    }
    std::string_view path = path_at == std::string_view::npos ? std::string_view() : text.substr(path_at);
    while (!path.empty() && (path.back() == '\n' || path.back() == ' ')) path.remove_suffix(1);
    unsigned long long start = 0;
    char permissions[5] = {};
    const bool parsed = std::sscanf(line, "%llx-%*[0-9a-f] %4s", &start, permissions) == 2;
    constexpr unsigned long long kArenaAlignment = 64ull << 20;  // glibc's HEAP_MAX_SIZE on 64-bit
    if (path.empty() && parsed && permissions[2] == 'x') current = &kinds.executable;
    else if (path.empty() && parsed && permissions[0] == 'r' && permissions[1] == 'w' && start % kArenaAlignment == 0) current = &kinds.arenas;
    else if (path.empty()) current = &kinds.anonymous;
    else if (path == "[heap]") current = &kinds.heap;
    else if (path.rfind("[stack", 0) == 0) current = &kinds.stack;
    else if (path.rfind("/SYSV", 0) == 0 || path.rfind("/dev/shm/", 0) == 0 || path.rfind("/memfd:", 0) == 0) current = &kinds.shared;
    else if (path.rfind("/dev/dri", 0) == 0) current = &kinds.device;
    else if (path.front() == '[') current = &kinds.anonymous;  // [vvar], [vdso], [anon:...]
    else current = &kinds.file;
  }
  std::fclose(file);
  return kinds;
}

double heap_free_kib() {
  const struct mallinfo2 info = mallinfo2();
  return static_cast<double>(info.fordblks) / 1024.0;
}

double slope_per_1000(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  if (x.size() < 2) return 0;
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  return sxx > 0 ? 1000 * sxy / sxx : 0;
}

FloorRise floor_rise(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size(), quarter = std::max<size_t>(1, n / 4);
  if (n < 2) return {};
  const auto lowest = [&](size_t from) { return *std::min_element(y.begin() + from, y.begin() + from + quarter); };
  const auto middle = [&](size_t from) { return (x[from] + x[from + quarter - 1]) / 2; };
  return {lowest(n - quarter) - lowest(0), middle(n - quarter) - middle(0)};
}

FloorRise half_floor_rise(const std::vector<double>& x, const std::vector<double>& y, bool second) {
  const size_t middle = x.size() / 2, from = second ? middle : 0, to = second ? x.size() : std::min(x.size(), middle + 1);
  return floor_rise({x.begin() + from, x.begin() + to}, {y.begin() + from, y.begin() + to});
}

bool floor_keeps_rising(const std::vector<double>& x, const std::vector<double>& y, double limit_kib) {
  return floor_rise(x, y).grows(limit_kib) && half_floor_rise(x, y, false).grows(limit_kib) &&
         half_floor_rise(x, y, true).grows(limit_kib);
}

}  // namespace demea::studio
