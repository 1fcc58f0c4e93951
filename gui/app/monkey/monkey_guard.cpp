#include "monkey/monkey_guard.hpp"

#include <execinfo.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <sys/stat.h>

namespace demea::studio {

namespace {

char g_action[512] = "before the first action";
unsigned g_seed = 0;

void on_fatal_signal(int signal) {
  char line[700];
  const int n = std::snprintf(line, sizeof line, "\nCRASH: signal %d (%s) during monkey action %s (seed %u)\n", signal,
                              strsignal(signal), g_action, g_seed);
  if (n > 0) (void)!::write(STDERR_FILENO, line, static_cast<size_t>(std::min<int>(n, sizeof line - 1)));
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

class SpinLock {
 public:
  explicit SpinLock(std::atomic_flag& flag) : flag_(flag) {
    while (flag_.test_and_set(std::memory_order_acquire)) {
    }
  }
  ~SpinLock() { flag_.clear(std::memory_order_release); }

 private:
  std::atomic_flag& flag_;
};

std::atomic<long long> g_action_index{-1};

// The watchdog asks the GUI thread for its stack (SIGUSR2) once a block passes the limit: where
// the event loop is stuck, printed while it is (addresses: addr2line -e demea-studio -f -C).
void on_stack_request(int) {
  void* frames[64];
  const int n = ::backtrace(frames, 64);
  const char header[] = "HANG: the GUI thread's stack while blocked:\n";
  (void)!::write(STDERR_FILENO, header, sizeof header - 1);
  ::backtrace_symbols_fd(frames, n, STDERR_FILENO);
}

}  // namespace

void set_monkey_action(long long index, const std::string& text) {
  g_action_index = index;
  std::snprintf(g_action, sizeof g_action, "%lld: %s", index, text.c_str());
}

void install_monkey_crash_handler(unsigned seed) {
  g_seed = seed;
  for (int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(signal, on_fatal_signal);
}

EventLoopWatchdog::EventLoopWatchdog(int hang_ms, int fatal_ms, QObject* parent)
    : QObject(parent), hang_ms_(hang_ms), fatal_ms_(fatal_ms) {
  last_beat_ = now_ms();
  gui_thread_ = ::pthread_self();
  void* warm[1];
  ::backtrace(warm, 1);  // loads the unwinder now, not inside the signal handler
  ::signal(SIGUSR2, on_stack_request);
  beat_.setInterval(20);
  connect(&beat_, &QTimer::timeout, this, [this] { last_beat_ = now_ms(); });
  beat_.start();
  thread_ = std::thread([this] { watch(); });
}

EventLoopWatchdog::~EventLoopWatchdog() {
  stop_ = true;
  thread_.join();
}

long long EventLoopWatchdog::now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void EventLoopWatchdog::pause() { paused_ = true; }

void EventLoopWatchdog::resume() {
  last_beat_ = now_ms();
  paused_ = false;
}

std::vector<EventLoopWatchdog::Block> EventLoopWatchdog::hangs() const {
  SpinLock lock(lock_);
  return hangs_;
}

EventLoopWatchdog::Block EventLoopWatchdog::longest() const {
  SpinLock lock(lock_);
  return longest_;
}

void EventLoopWatchdog::watch() {
  // One block is one stretch without a beat: reported once, when it ends, with its length.
  long long block_start = -1, block_action = -1;
  bool stack_asked = false;
  std::string block_text;
  double block_ms = 0;
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const long long beat = last_beat_, now = now_ms();
    const double gap = paused_ ? 0.0 : static_cast<double>(now - beat);
    if (gap > 100) {
      if (block_start != beat) {
        block_start = beat;
        stack_asked = false;
        block_action = g_action_index;
        block_text = g_action;
      }
      block_ms = gap;
      if (gap > hang_ms_ && !stack_asked) {
        stack_asked = true;
        ::pthread_kill(static_cast<pthread_t>(gui_thread_), SIGUSR2);
      }
      if (gap > fatal_ms_) {
        std::fprintf(stderr, "\nHANG: the event loop has been blocked for %.0f ms in monkey action %s; aborting\n", gap,
                     block_text.c_str());
        std::abort();
      }
      continue;
    }
    if (block_start < 0) continue;
    {
      SpinLock lock(lock_);
      const Block block{block_action, block_text, block_ms};
      if (block_ms > longest_.ms) longest_ = block;
      if (block_ms > hang_ms_) hangs_.push_back(block);
    }
    if (block_ms > hang_ms_)
      std::fprintf(stderr, "HANG: the event loop was blocked for %.0f ms in monkey action %s\n", block_ms, block_text.c_str());
    block_start = -1;
    stack_asked = false;
  }
}

void FolderSnapshot::add(const std::string& folder) {
  folders_.push_back(folder);
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::exists(fs::symlink_status(folder, error))) return;
  files_[folder] = {-1, 0};
  for (fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, error), end;
       !error && it != end; it.increment(error)) {
    struct stat info {};
    if (::lstat(it->path().c_str(), &info) != 0) continue;
    const long long size = S_ISDIR(info.st_mode) ? -1 : static_cast<long long>(info.st_size);
    files_[it->path().string()] = {size, static_cast<long long>(info.st_mtim.tv_sec) * 1000000000LL + info.st_mtim.tv_nsec};
  }
}

FolderSnapshot FolderSnapshot::retaken() const {
  FolderSnapshot now;
  for (const std::string& folder : folders_) now.add(folder);
  return now;
}

std::vector<std::string> FolderSnapshot::changesSince(const FolderSnapshot& before) const {
  std::vector<std::string> changes;
  for (const auto& [path, stamp] : files_) {
    const auto old = before.files_.find(path);
    if (old == before.files_.end()) changes.push_back("created " + path);
    else if (stamp.first >= 0 && old->second != stamp) changes.push_back("changed " + path);
  }
  for (const auto& [path, stamp] : before.files_)
    if (!files_.count(path)) changes.push_back("removed " + path);
  return changes;
}

}  // namespace demea::studio
