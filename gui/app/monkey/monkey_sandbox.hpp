#pragma once
// The folders a --monkey run may write to, prepared before the QApplication exists: a sandbox
// folder (--monkey-dir, or a new one under the system's temporary folder) whose home/ becomes
// HOME, XDG_CONFIG_HOME, XDG_DATA_HOME, XDG_CACHE_HOME, XDG_STATE_HOME and TMPDIR, so that
// Studio's settings, autosaves and temporary files stay inside it, and export targets: out/ (a
// good folder), full/ (a nearly full file system) and readonly/ (a read-only one). full/ and
// readonly/ are tmpfs mounts in a private mount namespace where the system allows one (root, or
// an unprivileged user namespace); elsewhere they are emulated (see `full_how`, `readonly_how`).
#include <string>

namespace demea::studio {

struct MonkeySandbox {
  std::string root, home, input, good, full, readonly, tmp;
  std::string real_home;  // HOME before the run pointed it into the sandbox
  std::string full_how, readonly_how;
};

// With --monkey or --monkey-restore in argv: makes the sandbox and points the environment into it
// (once; a --monkey-restore run after a killed --monkey run with the same --monkey-dir finds its
// autosave). nullptr without those options or when the folder cannot be made (printed).
const MonkeySandbox* prepare_monkey_sandbox(int argc, char** argv);
// The sandbox prepared above, or nullptr.
const MonkeySandbox* monkey_sandbox();

}  // namespace demea::studio
