#include "demea/core/progress.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>

namespace demea {

namespace {

std::atomic<bool> g_interrupted{false};
int g_active_bars = 0;
void (*g_previous_handler)(int) = SIG_DFL;

extern "C" void on_interrupt(int) { g_interrupted.store(true); }

std::string format_duration(double seconds) {
  if (!(seconds >= 0) || seconds > 359999) return "--:--";
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

}  // namespace

TerminalProgress::TerminalProgress(std::string label, Unit unit)
    : label_(std::move(label)), unit_(unit), start_(std::chrono::steady_clock::now()), last_draw_(start_) {
  if (g_active_bars++ == 0) {
    g_interrupted.store(false);
    g_previous_handler = std::signal(SIGINT, on_interrupt);
  }
}

TerminalProgress::~TerminalProgress() {
  if (!finished_ && last_total_ > 0) std::fputc('\n', stderr);
  if (--g_active_bars == 0) std::signal(SIGINT, g_previous_handler);
}

Progress TerminalProgress::progress() {
  Progress p;
  p.cancel = &g_interrupted;
  p.report = [this](long long done, long long total, const std::string& status) {
    return draw(done, total, status, false);
  };
  return p;
}

void TerminalProgress::finish(const std::string& status) {
  if (finished_) return;
  draw(last_total_ > 0 ? last_total_ : last_done_, last_total_, status, true);
  std::fputc('\n', stderr);
  finished_ = true;
}

bool TerminalProgress::draw(long long done, long long total, const std::string& status, bool force) {
  last_done_ = done;
  last_total_ = total;
  const auto now = std::chrono::steady_clock::now();
  const bool terminal = ::isatty(STDERR_FILENO) != 0;
  // A log file (no terminal) gets one line every 10 s instead of a redrawn bar.
  const auto interval = terminal ? std::chrono::milliseconds(100) : std::chrono::milliseconds(10000);
  if (!force && now - last_draw_ < interval) return !g_interrupted;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const char* clear = terminal ? "\r\x1b[2K" : "";
  if (total <= 0) {  // size unknown: no bar, just how long it has been running
    std::fprintf(stderr, "%s%s [%s] %s %s", clear, label_.c_str(), force ? "done" : "....",
                 format_duration(elapsed).c_str(), status.c_str());
  } else {
    const double fraction = static_cast<double>(done) / static_cast<double>(total);
    constexpr int kWidth = 24;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(static_cast<size_t>(kWidth), '.');
    for (int i = 0; i < filled && i < kWidth; ++i) bar[static_cast<size_t>(i)] = '#';
    const double eta = rate > 0 ? (static_cast<double>(total - done)) / rate : -1;
    char amounts[96];
    if (unit_ == Unit::Bytes)
      std::snprintf(amounts, sizeof amounts, "%.1f/%.1f MiB %.1f MiB/s", done / 1048576.0, total / 1048576.0,
                    rate / 1048576.0);
    else
      std::snprintf(amounts, sizeof amounts, "%lld/%lld %.1f/s", done, total, rate);
    std::fprintf(stderr, "%s%s [%s] %3d%% %s %s %s %s", clear, label_.c_str(), bar.c_str(),
                 static_cast<int>(fraction * 100), amounts, force ? "in" : "ETA",
                 format_duration(force ? elapsed : eta).c_str(), status.c_str());
  }
  if (!terminal && !force) std::fputc('\n', stderr);
  std::fflush(stderr);
  return !g_interrupted;
}

}  // namespace demea
