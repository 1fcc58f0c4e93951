#include "monkey/monkey_sandbox.hpp"

#include <fcntl.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace demea::studio {

namespace {

namespace fs = std::filesystem;

std::unique_ptr<MonkeySandbox>& sandbox_slot() {
  static std::unique_ptr<MonkeySandbox> sandbox;
  return sandbox;
}

bool write_text(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY);
  if (fd < 0) return false;
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  return ok;
}

// A private mount namespace: as root directly, else inside a new user namespace that maps this
// user to its root (Debian allows unprivileged user namespaces). Mounts made here vanish with the
// process and are seen by no one else.
bool enter_private_mounts() {
  const uid_t uid = ::geteuid();
  const gid_t gid = ::getegid();
  if (uid == 0) {
    if (::unshare(CLONE_NEWNS) != 0) return false;
  } else {
    if (::unshare(CLONE_NEWUSER | CLONE_NEWNS) != 0) return false;
    write_text("/proc/self/setgroups", "deny");
    if (!write_text("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1") ||
        !write_text("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1"))
      return false;
  }
  return ::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0;
}

// Fills the file system of `dir` up to `leave` bytes: writes until it is full, then gives back
// `leave` bytes, so a small file still fits and a mesh export fails part way.
void fill(const std::string& dir, off_t leave) {
  const std::string path = dir + "/filler";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::vector<char> block(4096, 'x');
  off_t written = 0;
  for (;;) {
    const ssize_t n = ::write(fd, block.data(), block.size());
    if (n <= 0) break;
    written += n;
  }
  if (::ftruncate(fd, std::max<off_t>(0, written - leave)) != 0) std::cerr << "monkey: cannot trim " << path << "\n";
  ::close(fd);
}

}  // namespace

const MonkeySandbox* monkey_sandbox() { return sandbox_slot().get(); }

const MonkeySandbox* prepare_monkey_sandbox(int argc, char** argv) {
  if (sandbox_slot()) return sandbox_slot().get();
  bool monkey = false;
  std::string root;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--monkey" || arg == "--monkey-restore" || arg.rfind("--monkey=", 0) == 0) monkey = true;
    if (arg == "--monkey-dir" && i + 1 < argc) root = argv[i + 1];
    if (arg.rfind("--monkey-dir=", 0) == 0) root = arg.substr(13);
  }
  if (!monkey) return nullptr;
  std::error_code error;
  if (root.empty()) {
    std::string pattern = (fs::temp_directory_path(error) / "demea-monkey-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) {
      std::cerr << "monkey: cannot make a sandbox folder under " << pattern << ": " << std::strerror(errno) << "\n";
      return nullptr;
    }
    root = pattern;
  }
  auto sandbox = std::make_unique<MonkeySandbox>();
  MonkeySandbox& s = *sandbox;
  s.root = fs::absolute(root, error).lexically_normal().string();
  s.home = s.root + "/home";
  s.input = s.root + "/input";
  s.good = s.root + "/out";
  s.full = s.root + "/full";
  s.readonly = s.root + "/readonly";
  s.tmp = s.root + "/tmp";
  for (const std::string& dir : {s.home, s.input, s.good, s.full, s.readonly, s.tmp, s.home + "/.config",
                                 s.home + "/.local/share", s.home + "/.cache", s.home + "/.local/state", s.home + "/runtime"})
    fs::create_directories(dir, error);
  if (!fs::is_directory(s.home)) {
    std::cerr << "monkey: cannot make the sandbox folders in " << s.root << "\n";
    return nullptr;
  }
  ::chmod((s.home + "/runtime").c_str(), 0700);
  const char* home = std::getenv("HOME");
  s.real_home = home ? home : "";
  ::setenv("HOME", s.home.c_str(), 1);
  ::setenv("XDG_CONFIG_HOME", (s.home + "/.config").c_str(), 1);
  ::setenv("XDG_DATA_HOME", (s.home + "/.local/share").c_str(), 1);
  ::setenv("XDG_CACHE_HOME", (s.home + "/.cache").c_str(), 1);
  ::setenv("XDG_STATE_HOME", (s.home + "/.local/state").c_str(), 1);
  ::setenv("XDG_RUNTIME_DIR", (s.home + "/runtime").c_str(), 1);
  ::setenv("TMPDIR", s.tmp.c_str(), 1);
  if (enter_private_mounts() &&
      ::mount("tmpfs", s.full.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=512k,mode=0777") == 0) {
    fill(s.full, 24 * 1024);
    s.full_how = "a tmpfs of 512 KiB filled to 24 KiB free";
    if (::mount("tmpfs", s.readonly.c_str(), "tmpfs", MS_NOSUID | MS_NODEV | MS_RDONLY, "size=64k,mode=0777") == 0)
      s.readonly_how = "a read-only tmpfs";
  }
  if (s.full_how.empty()) {
    // No mount namespace: a path below a plain file, where every write fails (ENOTDIR).
    fs::remove_all(s.full, error);
    std::ofstream(s.full) << "not a folder\n";
    s.full_how = "emulated: a plain file, so writes below it fail (no private mount namespace here)";
  }
  if (s.readonly_how.empty()) {
    ::chmod(s.readonly.c_str(), 0555);
    s.readonly_how = ::geteuid() == 0 ? "emulated: mode 0555, which root can still write (no private mount namespace here)"
                                      : "mode 0555";
  }
  sandbox_slot() = std::move(sandbox);
  return sandbox_slot().get();
}

}  // namespace demea::studio
