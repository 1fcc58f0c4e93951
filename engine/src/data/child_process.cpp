#include "child_process.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>

#include "demea/core/error.hpp"
#include "demea/core/progress.hpp"

extern char** environ;

namespace demea::detail {

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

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

}  // namespace demea::detail
