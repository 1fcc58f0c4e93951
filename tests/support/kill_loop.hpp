#pragma once
// SIGKILL at random moments (issue 17's "kills at the worst moment"), shared by the writer tests:
// a forked child rewrites a file in a loop, alternating two versions, and is killed at a random
// moment: every other kill anywhere within its first few writes (preparing, writing, renaming),
// the others as soon as, or a random moment after, its temporary file appeared (inside the write
// itself, where a kill does the most harm). The caller checks what each kill left.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <random>
#include <thread>

namespace demea::testing {

struct KillReport {
  int kills = 0;
  int mid_write = 0;  // kills after which a temporary was lying in the folder: they hit a write
  double write_seconds = 0;
};

// The names in `dir` that contain ".tmp-" (atomic writers' temporaries).
inline size_t temporaries_in(const std::filesystem::path& dir) {
  size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    n += entry.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

// write(version) writes version 0 or 1; after_kill(kill) runs after each kill, before the next
// write(0) (which must remove the killed writer's temporary). Returns false in *failed_alone when a
// child exited by itself (its write threw).
inline KillReport kill_repeatedly(int kills, const std::filesystem::path& dir, const std::function<void(int)>& write,
                                  const std::function<void(int)>& after_kill, bool* failed_alone) {
  KillReport report;
  const auto start = std::chrono::steady_clock::now();
  write(0);
  report.write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> moment(0.0, 3.0 * report.write_seconds + 0.002);
  *failed_alone = false;
  for (int kill = 0; kill < kills; ++kill) {
    const pid_t child = ::fork();
    if (child < 0) return report;
    if (child == 0) {
      for (int version = 1;; version = 1 - version) {
        try {
          write(version);
        } catch (...) {
          ::_exit(3);
        }
      }
    }
    if (kill % 2 == 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng)));
    } else {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (temporaries_in(dir) == 0 && std::chrono::steady_clock::now() < give_up)
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      if (kill % 4 == 3) std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng) * 0.05));
    }
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    if (!WIFSIGNALED(status)) *failed_alone = true;
    report.kills += 1;
    report.mid_write += temporaries_in(dir) > 0;
    after_kill(kill);
    write(0);
  }
  return report;
}

}  // namespace demea::testing
